<?xml version="1.0"?>
<!--
  TFE731-2 class two-spool turbofan for the towflight learjet35 model.
  Written for towflight from public figures (see ../README.md): 3500 lbf static sea-level take-off
  thrust, bypass ratio 2.67, take-off TSFC about 0.49 lb/(lbf h).
  The thrust tables are not manufacturer data. They follow the simple lapse model
    MilThrust / 3500 = sigma^0.8 * (1 - 0.6 M + 0.4 M^2)
    IdleThrust / 3500 = max(0, 0.06 sigma^0.8 (1 - 2 M))
  with sigma the ISA density ratio at the density altitude (column, ft) and M the Mach number (row).
-->
<turbine_engine name="TFE731-2">
  <milthrust unit="LBS"> 3500.0 </milthrust>
  <bypassratio> 2.67 </bypassratio>
  <tsfc> 0.49 </tsfc>
  <bleed> 0.02 </bleed>
  <idlen1> 25.0 </idlen1>
  <idlen2> 55.0 </idlen2>
  <maxn1> 100.0 </maxn1>
  <maxn2> 100.0 </maxn2>
  <augmented> 0 </augmented>
  <injected> 0 </injected>

  <function name="IdleThrust">
    <table>
      <independentVar lookup="row">velocities/mach</independentVar>
      <independentVar lookup="column">atmosphere/density-altitude</independentVar>
      <tableData>
               -10000       0   10000   20000   30000   40000   50000
        0.0    0.0752  0.0600  0.0471  0.0363  0.0273  0.0195  0.0133
        0.2    0.0451  0.0360  0.0282  0.0218  0.0164  0.0117  0.0080
        0.4    0.0150  0.0120  0.0094  0.0073  0.0055  0.0039  0.0027
        0.6    0.0000  0.0000  0.0000  0.0000  0.0000  0.0000  0.0000
        1.0    0.0000  0.0000  0.0000  0.0000  0.0000  0.0000  0.0000
      </tableData>
    </table>
  </function>

  <function name="MilThrust">
    <table>
      <independentVar lookup="row">velocities/mach</independentVar>
      <independentVar lookup="column">atmosphere/density-altitude</independentVar>
      <tableData>
               -10000       0   10000   20000   30000   40000   50000
        0.0    1.2541  1.0000  0.7846  0.6043  0.4554  0.3258  0.2218
        0.2    1.1237  0.8960  0.7030  0.5415  0.4081  0.2919  0.1988
        0.4    1.0334  0.8240  0.6465  0.4979  0.3753  0.2685  0.1828
        0.6    0.9832  0.7840  0.6152  0.4738  0.3571  0.2554  0.1739
        0.8    0.9732  0.7760  0.6089  0.4689  0.3534  0.2528  0.1721
        1.0    1.0033  0.8000  0.6277  0.4834  0.3643  0.2607  0.1775
      </tableData>
    </table>
  </function>
</turbine_engine>
