"""The winch: how fast the cable leaves the drum (the paper's u_c) and what drives it.

The simulation loop's actor beside the tow point (``base.Winch``): ``schedule.ScheduleWinch``
(u_c given), ``motor.MotorWinch`` (a drum following the payout command), and
``constant_tension.ConstantTensionWinch`` (a drum holding a tension); ``drum`` is their drum,
motor, clutch and speed controller. docs/winch.md.
"""
