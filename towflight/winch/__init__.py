"""The winch: how fast the cable leaves the drum (the paper's u_c) and what drives it."""
