import deltaph
import pytest
from deltaph import paper


@pytest.fixture
def robot():
    return deltaph.DeltaRobot.paper()


@pytest.fixture
def case1():
    """Section 4.1, Case 1 (SI units), from its one source (deltaph/paper/cells/case1.toml)."""
    return paper.cell("case1").task


@pytest.fixture
def case2():
    """Section 4.1, Case 2 (SI units), from its one source (deltaph/paper/cells/case2.toml)."""
    return paper.cell("case2").task


@pytest.fixture(scope="module", params=["case1", "case2"])
def cell(request):
    """Each of the paper's two cells (robot, task, limits)."""
    return paper.cell(request.param)


def limits_with(cfg, jerk):
    """The cell's joint limits with the joint jerk limit ``jerk`` (rad/s³, or None)."""
    lim = cfg.limits
    return lim.replace(jerk=jerk)
