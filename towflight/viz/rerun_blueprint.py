"""The layout a rerun recording opens on: the 3-D scene and colour scale beside the plots."""

from __future__ import annotations

import rerun.blueprint as rrb

from towflight.viz.rerun_entities import BODY, LEGEND, TIMELINE, TRAIL_AIRCRAFT, TRAIL_BODY
from towflight.viz.rerun_series import Plot


def build_blueprint(plots: list[Plot]) -> rrb.Blueprint:
    """The scene (following the body, trails accumulated up to the cursor), the colour scale
    under it, and one time-series view per plot of ``plots`` (rerun_series.plots_for)."""
    everything_so_far = rrb.VisibleTimeRanges(
        timeline=TIMELINE,
        start=rrb.TimeRangeBoundary.infinite(),
        end=rrb.TimeRangeBoundary.cursor_relative(seconds=0.0),
    )
    scene = rrb.Spatial3DView(
        name="Scene (x forward, z up)",
        origin="world",
        overrides={TRAIL_AIRCRAFT: everything_so_far, TRAIL_BODY: everything_so_far},
        # The camera follows the body: the scene spans kilometres, the body is 2.8 m long.
        eye_controls=rrb.EyeControls3D(kind=rrb.Eye3DKind.Orbital, tracking_entity=BODY),
    )
    legend = rrb.Spatial2DView(
        name="Cable tension colour scale",
        origin=LEGEND,
        # Room for the tick labels under the 256 x 16 pixel bar.
        visual_bounds=rrb.VisualBounds2D(x_range=[-40.0, 296.0], y_range=[-6.0, 44.0]),
    )
    views = [rrb.TimeSeriesView(name=plot.title, origin=plot.origin) for plot in plots]
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Vertical(scene, legend, row_shares=[8.0, 1.0]),
            rrb.Vertical(*views, row_shares=[plot.share for plot in plots]),
            column_shares=[3.0, 2.0],
        ),
        collapse_panels=False,
    )
