"""The metrics of analysis/metrics.py against cases whose answer is known in closed form.

Each measure is fed a synthetic signal or path built from its definition's analytic limit
(a sine on a ramp, an exact arc, a path flown late, an exponential approach, a decaying
swing), so a wrong window, a lopsided average or a wrong sign shows as a number off.
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from towflight.analysis.metrics import (
    centred_moving_average,
    circle_fit,
    dominant_period,
    heading_lag,
    horizontal_distance,
    max_abs_difference,
    orbit_radius,
    path_to_path_distance,
    run_summary,
    settle_time,
    swing_period,
    tension_ripple,
    throttle_cost,
    window_metrics,
)


# ----------------------------------------------------------------- the ripple metric
@pytest.mark.parametrize("period", [2.0, 10.0])
def test_ripple_of_a_sine_on_a_ramp(period, measured):
    """A sine on a ramp: the centred mean removes the ramp exactly and attenuates the sine by
    the boxcar's known response, so the ripple is known in closed form.

    On dt = 0.1 s the 5 s mean is over 51 samples; for a sine of angular frequency w it is the
    sine times D = sin(51 w dt / 2) / (51 sin(w dt / 2)), so the residual is (1 - D) times the
    sine, whose RMS over whole periods of samples is exactly amplitude / sqrt(2). Only rounding
    separates the two (relative 1e-9 allows for it); a window off by one sample, a one-sided
    average or a ramp left in would be off by more than 1e-3.
    """
    dt, amplitude = 0.1, 7.0
    time = np.arange(0, 601) * dt
    omega = 2.0 * math.pi / period
    signal = 1000.0 + 12.0 * time + amplitude * np.sin(omega * time)
    rms, first, last = tension_ripple(time, signal, start=20.0)
    response = math.sin(51 * omega * dt / 2) / (51 * math.sin(omega * dt / 2))
    expected = amplitude * (1.0 - response) / math.sqrt(2.0)
    measured(f"ripple of a {period:g} s sine, amplitude 7", rms)
    measured(f"ripple expected for the {period:g} s sine", expected)
    assert rms == pytest.approx(expected, rel=1e-9)
    assert (first, last) == pytest.approx((20.0, 29.9))  # half-open: 100 samples, whole periods


def test_ripple_window_is_cut_where_the_average_ends(measured):
    """Near the run's end the centred mean does not exist: the ripple uses only what is left."""
    time = np.arange(0, 601) * 0.1
    signal = 3.0 * time + np.sin(time)
    average = centred_moving_average(time, signal)
    assert np.isnan(average[:25]).all() and np.isnan(average[-25:]).all()
    assert np.isfinite(average[25:-25]).all()
    # a pure ramp has no ripple at all (the centred mean of a line is the line)
    ramp_rms, _, _ = tension_ripple(time, 5.0 + 2.0 * time, start=10.0)
    measured("ripple of a pure ramp, N", ramp_rms)
    assert ramp_rms < 1e-10  # rounding of cumulative sums of values up to ~120
    _, first, last = tension_ripple(time, signal, start=54.0)
    measured("ripple window cut at the run's end, last time used, s", last)
    assert (first, last) == pytest.approx((54.0, 57.5))
    assert all(math.isnan(v) for v in tension_ripple(time, signal, start=58.0))


def test_circle_fit_recovers_a_known_circle(measured):
    """An exact arc of 97 deg: the algebraic fit is exact for points on a circle (rounding)."""
    angle = np.linspace(0.3, 2.0, 200)
    x, y, r = circle_fit(1500.0 + 2005.0 * np.sin(angle), 2005.0 - 2005.0 * np.cos(angle))
    measured("circle fit of an exact 2005 m arc, m", r)
    assert (x, y, r) == pytest.approx((1500.0, 2005.0, 2005.0), rel=1e-10)


def test_window_metrics_peaks_are_the_window_s_own():
    """Peaks are taken inside the window only: a spike just outside it does not count."""
    time = np.arange(0, 401) * 0.1
    aircraft = 2000.0 + 0.0 * time
    body = 900.0 + 0.0 * time
    aircraft[np.argmin(np.abs(time - 9.9))] = 5000.0  # just before the window
    aircraft[np.argmin(np.abs(time - 14.0))] = 2300.0
    body[np.argmin(np.abs(time - 19.9))] = 950.0  # the window's last sample
    m = window_metrics(
        {"time_s": time, "tension_aircraft_end_N": aircraft, "tension_body_end_N": body}, 10.0
    )
    assert (m.peak_aircraft_end, m.peak_body_end) == (2300.0, 950.0)
    assert (m.start, m.end) == pytest.approx((10.0, 19.9))
    assert m.ripple_rms > 0.0 and m.fast_ripple_rms > 0.0


# ----------------------------------------------------------------- two runs
def _circle_run(time: np.ndarray, radius: float, rate: float, delay: float = 0.0) -> dict:
    """A point flying a right turn of ``radius`` at ``rate`` (rad/s), ``delay`` s late."""
    angle = rate * np.maximum(time - delay, 0.0)
    x, y = radius * np.sin(angle), radius * (1.0 - np.cos(angle))
    return {"time_s": time, "aircraft_x_m": x, "aircraft_y_m": y, "body_x_m": x, "body_y_m": y}


def test_a_late_path_differs_at_the_same_time_but_not_as_a_path(measured):
    """The same circle flown 3 s later: at the same time the two are a chord apart,
    2 R sin(omega 3 s / 2), but as paths they coincide (the late one's points all lie on the
    early one's); the other way round, the early path's last 3 s are not on the late path."""
    radius, rate, delay = 2005.0, 0.0748, 3.0
    early = _circle_run(np.arange(0, 201) * 0.1, radius, rate)
    time_late = np.arange(30, 201) * 0.1
    late = _circle_run(time_late, radius, rate, delay)
    chord = 2.0 * radius * math.sin(rate * delay / 2.0)
    times, distance = horizontal_distance(late, early, "aircraft")
    assert times[0] == pytest.approx(3.0) and times.size == time_late.size
    assert distance == pytest.approx(np.full(times.size, chord), rel=1e-9)
    as_path = path_to_path_distance(late, early, "aircraft")
    measured("path to path of a late circle, m", as_path)
    assert as_path < 1e-6
    assert path_to_path_distance(early, late, "aircraft") == pytest.approx(chord, rel=1e-6)


def test_max_abs_difference_only_at_common_times():
    a = {"time_s": np.arange(0, 101) * 0.1, "x": np.arange(0, 101) * 0.1}
    b = {"time_s": np.arange(50, 151) * 0.1, "x": 2.0 * np.arange(50, 151) * 0.1}
    # common times 5..10 s: |t - 2 t| is largest at t = 10 s; b's 20 s at 15 s is not compared
    assert max_abs_difference(a, b, "x") == pytest.approx(10.0)
    assert math.isnan(max_abs_difference(a, {"time_s": np.array([50.0]), "x": [0.0]}, "x"))


# ----------------------------------------------------------------- orbits
def test_orbit_radius_of_an_arc_a_straight_line_and_a_wide_arc():
    angle = np.linspace(0.0, 0.8, 300)
    assert orbit_radius(300.0 + 1800.0 * np.cos(angle), 1800.0 * np.sin(angle)) == (
        pytest.approx(1800.0, rel=1e-10)
    )
    line = np.linspace(0.0, 3000.0, 300)
    assert orbit_radius(line, 0.5 * line + 7.0) == math.inf
    # a 2 km stretch of a 10,000 km circle (5 cm off its chord) still has a curvature to find
    wide = np.linspace(0.0, 2e-4, 300)
    radius = orbit_radius(1e7 * np.sin(wide), 1e7 * (1 - np.cos(wide)))
    assert radius == pytest.approx(1e7, rel=1e-6)
    assert math.isnan(orbit_radius([0.0, 1.0], [0.0, 1.0]))


def _steady_orbit(duration: float = 200.0, dt: float = 0.1) -> dict[str, np.ndarray]:
    """A run that ends in a steady orbit: the aircraft on a 2005 m circle, the body on a
    concentric 1800 m one, 800 m below with a 10 s bob of 5 m; the tensions oscillate with a
    10 s period (so that their extremes fall on samples) and a payout spike at t = 12 s."""
    time = np.arange(0, round(duration / dt) + 1) * dt
    angle = 0.0748 * time
    wave = np.cos(2.0 * math.pi * time / 10.0)
    aircraft_end = 3000.0 + 100.0 * wave
    aircraft_end[120] = 3500.0
    return {
        "time_s": time,
        "aircraft_x_m": 2005.0 * np.sin(angle),
        "aircraft_y_m": 2005.0 - 2005.0 * np.cos(angle),
        "aircraft_z_m": -0.5 * time,
        "body_x_m": 1800.0 * np.sin(angle - 0.3),
        "body_y_m": 2005.0 - 1800.0 * np.cos(angle - 0.3),
        "body_z_m": -0.5 * time + 800.0 + 5.0 * wave,
        "tension_aircraft_end_N": aircraft_end,
        "tension_body_end_N": 1000.0 - 50.0 * wave,
    }


@pytest.mark.parametrize("as_frame", [False, True])
def test_run_summary_of_a_steady_orbit(as_frame):
    """The extremes over the whole run (the spike at 12 s included), the settled values over
    the last quarter (150-200 s: five whole periods plus one sample at the crest, so the
    means are 100/501 N, -50/501 N and 5/501 m off the centre lines); the body 0.3 rad behind
    on its concentric circle."""
    run = _steady_orbit()
    summary = run_summary(pd.DataFrame(run) if as_frame else run)
    assert (summary.simulated_time, summary.tail_start) == pytest.approx((200.0, 150.0))
    assert summary.tension_aircraft_end_max == 3500.0
    assert summary.tension_aircraft_end_min == pytest.approx(2900.0, rel=1e-12)
    assert summary.tension_body_end_max == pytest.approx(1050.0, rel=1e-12)
    assert summary.tension_body_end_min == pytest.approx(950.0, rel=1e-12)
    assert summary.tension_aircraft_end_tail_mean == pytest.approx(3000.0 + 100.0 / 501)
    assert summary.tension_body_end_tail_mean == pytest.approx(1000.0 - 50.0 / 501)
    assert summary.body_below_aircraft == pytest.approx(800.0 + 5.0 / 501)
    assert summary.body_below_aircraft_min == pytest.approx(795.0, rel=1e-12)
    assert summary.body_below_aircraft_max == pytest.approx(805.0, rel=1e-12)
    assert summary.aircraft_orbit_radius == pytest.approx(2005.0, rel=1e-9)
    assert summary.body_orbit_radius == pytest.approx(1800.0, rel=1e-9)
    assert summary.body_inside == pytest.approx(205.0, rel=1e-7)
    assert summary.body_lag_angle == pytest.approx(0.3, rel=1e-9)
    assert summary.body_lag_distance == pytest.approx(540.0, rel=1e-9)
    row = summary.as_dict()
    assert row["tension_body_end_min_N"] == summary.tension_body_end_min
    assert row["body_orbit_radius_m"] == summary.body_orbit_radius
    assert row["body_lag_angle_rad"] == summary.body_lag_angle
    assert row["tail_start_s"] == summary.tail_start and len(row) == 16


def test_run_summary_of_a_straight_tow_and_bad_tails():
    """A straight tail determines no circle: the orbit measures are NaN (steady.json's null),
    the depth is still measured."""
    run = _steady_orbit()
    for point in ("aircraft", "body"):
        run[f"{point}_x_m"] = 150.0 * run["time_s"]
        run[f"{point}_y_m"] = np.zeros_like(run["time_s"])
    summary = run_summary(run, tail_fraction=1.0)
    assert summary.tail_start == 0.0
    assert math.isnan(summary.aircraft_orbit_radius) and math.isnan(summary.body_orbit_radius)
    assert math.isnan(summary.body_lag_distance)
    assert summary.body_below_aircraft == pytest.approx(800.0 + 5.0 / 2001)
    for bad in (0.0, 1.5):
        with pytest.raises(ValueError, match="tail_fraction"):
            run_summary(run, tail_fraction=bad)


def test_heading_lag_of_a_late_turn_across_the_wrap():
    """A turn flown 2.5 s late at 0.0748 rad/s, heading wrapped to (-pi, pi]: lag 2.5 s."""
    time = np.arange(200, 901) * 0.1
    flown = 0.0748 * (time - 10.0 - 2.5)
    wrapped = np.angle(np.exp(1j * flown))
    assert heading_lag(wrapped, time, 0.0748, turn_start=10.0) == pytest.approx(2.5, rel=1e-9)
    # from past the first wrap on (heading 3.5 rad, stored as -2.8): the same lag
    late = time >= 60.0
    assert heading_lag(wrapped[late], time[late], 0.0748, 10.0) == pytest.approx(2.5, rel=1e-9)


# ----------------------------------------------------------------- oscillations
def test_settle_time_of_an_exponential_approach():
    """x = 100 (1 + 0.5 exp(-(t - 10) / 2)) after t = 10 s is within 0.5 % of its end value
    from 2 ln(100) s on; the measure is the last sample outside, so within one dt below."""
    dt, tau = 0.01, 2.0
    time = np.arange(0, 6001) * dt
    values = 100.0 * (1.0 + 0.5 * np.exp(-np.maximum(time - 10.0, 0.0) / tau))
    expected = tau * math.log(100.0)
    measured = settle_time(time, values, after=10.0)
    assert expected - dt - 1e-9 <= measured <= expected
    assert settle_time(time, np.full_like(time, 3.0), after=10.0) == 0.0


def test_dominant_period_of_a_sine_on_a_quadratic_trend():
    """A 1.7 s sine on a parabola: the peak bin is the one nearest 1/1.7 Hz (resolution
    1 / (N dt) in frequency), whatever the trend."""
    dt, window = 0.1, 15.0
    time = np.arange(0, 601) * dt
    values = 2000.0 + 3.0 * time - 0.05 * time**2 + 4.0 * np.sin(2.0 * math.pi * time / 1.7)
    period = dominant_period(time, values, start=20.0, window=window)
    samples = int(round(window / dt)) + 1
    assert abs(1.0 / period - 1.0 / 1.7) <= 0.5 / (samples * dt) + 1e-12


def test_swing_period_of_a_decaying_sideways_swing():
    """The body swings across a straight tow (along x) as 20 exp(-t/5) sin(2 pi t / 7 + 0.3):
    zero crossings every 3.5 s; on a grid each is found within one dt, so the mean of five
    spacings is within dt / 5 and the period (twice it) within 2 dt / 5."""
    dt, period = 0.05, 7.0
    time = np.arange(0, 1201) * dt
    start = 10.0
    phase = 2.0 * math.pi * (time - start) / period + 0.3
    columns = {
        "time_s": time,
        "aircraft_x_m": 150.0 * time,
        "aircraft_y_m": np.zeros_like(time),
        "aircraft_vx_m_s": np.full_like(time, 150.0),
        "aircraft_vy_m_s": np.zeros_like(time),
        "body_x_m": 150.0 * time - 1000.0,
        "body_y_m": 20.0 * np.exp(-(time - start) / 5.0) * np.sin(phase),
    }
    assert swing_period(columns, start) == pytest.approx(period, abs=2 * dt / 5 + 1e-9)
    columns["body_y_m"] = np.zeros_like(time)  # no swing: no crossings, no period
    assert math.isnan(swing_period(columns, start))


# ----------------------------------------------------------------- the tow's cost
def test_throttle_cost_measures_the_untowed_flight_over_the_towed_run():
    """A towed run stopped at 10 s against an untowed flight of 20 s: the untowed means are
    over the same first 10 s (its throttle rises after them, which must not count)."""
    time = np.arange(0, 201) * 0.1
    untowed = {
        "time_s": time,
        "aircraft_x_m": 150.0 * time,
        "aircraft_y_m": np.zeros_like(time),
        "aircraft_throttle": np.where(time <= 10.0 + 1e-9, 0.5, 0.9),
        "aircraft_airspeed_m_s": np.where(time <= 10.0 + 1e-9, 150.0, 120.0),
    }
    towed = {name: values[:101].copy() for name, values in untowed.items()}
    towed["aircraft_throttle"] = np.full(101, 0.62)
    towed["aircraft_airspeed_m_s"] = np.linspace(150.0, 148.0, 101)
    towed["aircraft_y_m"] = 0.03 * towed["time_s"] ** 2
    cost = throttle_cost(towed, untowed, trim_towed=0.55, trim_untowed=0.45)
    assert cost.cost == pytest.approx(0.12)
    assert (cost.mean_untowed, cost.min_airspeed_untowed) == pytest.approx((0.5, 150.0))
    assert (cost.mean_airspeed_towed, cost.min_airspeed_towed) == pytest.approx((149.0, 148.0))
    assert cost.aircraft_path_difference_max == pytest.approx(3.0)
    assert (cost.trim_towed, cost.trim_untowed) == (0.55, 0.45)
