"""A recording photographed in rerun's real viewer (headless, software Vulkan) shows its data.

``crosscheck screenshot`` drives the native viewer binary of the rerun-sdk wheel through
``rerun viewer-mcp``; on a machine without a GPU it needs Mesa's software Vulkan driver (apt
``mesa-vulkan-drivers libvulkan1``, installed by ``.ci/run``). The test photographs the
Overview and the Report of a two-source recording and checks that the engine's colour (the
3D vehicle and its series) is on screen: a viewer that opens the file empty shows none.
"""

from __future__ import annotations

import matplotlib.image
import numpy as np
import pytest
from recording_case import record_case
from system_packages import require_packages

from harness.nightly.record import screenshot, signals

#: A pixel "is" a source's colour within this distance per channel [0..255]: the viewer shades
#: 3D boxes and antialiases lines, so only a share of the drawn pixels is the exact colour.
COLOUR_DISTANCE = 40
#: Pixels of the engine's colour a tab with its vehicle and series must show (of 1.6e6): a few
#: series lines and the 3D view give tens of thousands; text and icons give none.
MIN_COLOURED_PIXELS = 2000
#: Pixels of an engine's colour the Work-precision tab must show: one study's three points and
#: two segments (its exudyn trapezoidal) give several hundred (716 measured); text gives none.
MIN_STUDY_PIXELS = 150


#: What rerun's native viewer needs to render without a GPU (Mesa's software Vulkan).
VIEWER_PACKAGES = ("mesa-vulkan-drivers", "libvulkan1")


def coloured_pixels(path, rgb) -> int:
    """How many pixels of a PNG are within COLOUR_DISTANCE of ``rgb``."""
    image = matplotlib.image.imread(path)[..., :3] * 255.0
    return int((np.abs(image - np.array(rgb)).max(axis=-1) <= COLOUR_DISTANCE).sum())


@pytest.mark.slow
def test_every_requested_tab_is_photographed_with_its_data(tmp_path):
    require_packages(*VIEWER_PACKAGES)
    case = record_case(tmp_path / "two.rrd", ("mujoco",))
    shots = screenshot.screenshot(case.info.path, tmp_path / "shots", time_s=1.0,
                                  only=["Overview", "Report"])
    assert [s.tab for s in shots] == ["Overview", "Report"]
    assert [s.path.name for s in shots] == ["00-overview.png", "06-report.png"]  # 7 tabs
    orange = signals.colour("mujoco", ["mujoco"])
    overview, report = (s.path for s in shots)
    assert coloured_pixels(overview, orange) >= MIN_COLOURED_PIXELS
    assert coloured_pixels(report, orange) < MIN_COLOURED_PIXELS  # text only: the control


def test_negative_control_a_blank_image_has_no_data_pixels(tmp_path):
    blank = tmp_path / "blank.png"
    matplotlib.image.imsave(blank, np.full((100, 160, 3), 0.05))
    assert coloured_pixels(blank, signals.colour("mujoco", ["mujoco"])) == 0


def test_an_absent_system_package_skips_outside_ci_and_fails_on_ci():
    """The guard above, with a package no machine has: a skip naming it, or on CI a failure."""
    absent = "crosscheck-no-such-package"
    with pytest.raises(pytest.skip.Exception, match=absent):
        require_packages(absent, ci="false")
    with pytest.raises(pytest.fail.Exception, match=f"CI=true.*{absent}"):
        require_packages(absent, ci="true")
    require_packages(ci="true")  # nothing needed: nothing happens


@pytest.mark.slow
def test_the_studies_tabs_are_photographed_with_their_curves(tmp_path):
    """``frequency.rrd`` (static data only, no timeline) and the Work-precision tab of a
    recording with convergence studies: each engine's curves are on screen, and the Report
    beside them, text only, is the control."""
    from test_record_studies import STUDIES, frequency_check

    from harness.nightly.record.studies import record_frequency

    require_packages(*VIEWER_PACKAGES)
    path = tmp_path / "frequency.rrd"
    record_frequency(path, [frequency_check("mujoco"), frequency_check("exudyn", seed=1)],
                     report_text="# Frequency\n", properties={"run_id": "test"})
    frequency, report = screenshot.screenshot(path, tmp_path / "frequency")
    assert (frequency.tab, report.tab) == ("Frequency", "Report")
    blue = signals.colour("exudyn", ["exudyn"])
    assert coloured_pixels(frequency.path, blue) >= MIN_COLOURED_PIXELS
    assert coloured_pixels(report.path, blue) < MIN_COLOURED_PIXELS
    case = record_case(tmp_path / "convergence.rrd", ("mujoco",), studies=STUDIES)
    (work,) = screenshot.screenshot(case.info.path, tmp_path / "work", only=["Work-precision"])
    assert work.path.name == "06-work-precision.png"  # before the Report, the 8th tab
    assert coloured_pixels(work.path, blue) >= MIN_STUDY_PIXELS
    assert coloured_pixels(report.path, blue) < MIN_STUDY_PIXELS
