"""``nailkit plan``: on a real ``perceive --json`` output, and one-line errors (exit 2) on bad input."""

from __future__ import annotations

import contextlib
import io
import json

import pytest
from test_planning_tasks import line_task

from nailkit.cli import main
from nailkit.planning.plan import Plan


def _run(argv) -> tuple[int, str]:
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        code = main(argv)
    return code, out.getvalue()


@pytest.fixture(scope="module")
def perceived(tmp_path_factory):
    """A ``perceive --json`` document of a real rendered scene."""
    path = tmp_path_factory.mktemp("plan") / "task.json"
    code, text = _run(["perceive", "--seed", "3", "--json"])
    assert code == 0
    path.write_text(text)
    return path


def test_plan_of_a_perceive_output(perceived, tmp_path):
    plot, script = tmp_path / "plan.png", tmp_path / "plan.script"
    code, text = _run(["plan", "--task", str(perceived), "--json", "--plot", str(plot), "--urscript", str(script)])
    assert code == 0
    data = json.loads(text)
    plan = Plan.from_dict(data)
    assert plan.cable == "usb-6mm"  # from the perceive output's scenario
    assert data["grasp"]["node_index"] in data["grasp"]["candidates"]
    assert len(data["G_m"]) == len(json.loads(perceived.read_text())["estimate"]["slots"]) + 1
    assert plot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and plot.stat().st_size > 10_000
    assert "movel(p[" in script.read_text()


def test_plan_text_summary_and_delta(perceived):
    code, text = _run(["plan", "--task", str(perceived), "--delta", "20"])
    assert code == 0 and text.startswith("plan nailkit.plan/1") and "routing: grasp offset guide insert" in text
    _, near = _run(["plan", "--task", str(perceived), "--delta", "0", "--json"])
    _, far = _run(["plan", "--task", str(perceived), "--delta", "20", "--json"])
    assert json.loads(far)["G_m"][1][2] - json.loads(near)["G_m"][1][2] == pytest.approx(0.02, abs=1e-12)


def _task_file(tmp_path, estimate: dict, name="task.json"):
    path = tmp_path / name
    path.write_text(json.dumps(estimate))
    return str(path)


def _bad_inputs():
    good = line_task().to_dict()
    nan = json.loads(json.dumps(good))
    nan["slots"][0]["centre_m"][1] = float("nan")
    one = {**good, "nodes": good["nodes"][:1], "directions": good["directions"][:1]}
    return {
        "missing key": ({k: v for k, v in good.items() if k != "directions"}, "usb-6mm", "directions"),
        "NaN": (nan, "usb-6mm", "non-finite"),
        "one node": (one, "usb-6mm", "at least 2"),
        "zero slots": ({**good, "slots": []}, "usb-6mm", "zero slots"),
        "cable wider than every slot": ({"estimate": good}, "pvc-hose-20mm", "wider than every slot"),
        "no cable named": (good, None, "give --cable"),
    }


@pytest.mark.parametrize("case", list(_bad_inputs()))
def test_bad_input_is_one_line_and_exit_2(case, tmp_path, capsys):
    estimate, cable, message = _bad_inputs()[case]
    argv = ["plan", "--task", _task_file(tmp_path, estimate)] + (["--cable", cable] if cable else [])
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("nailkit plan: error:") and message in err


def test_unreadable_task_and_bad_plot_name(tmp_path, capsys):
    assert main(["plan", "--task", str(tmp_path / "absent.json"), "--cable", "usb-6mm"]) == 2
    (tmp_path / "broken.json").write_text("{not json")
    assert main(["plan", "--task", str(tmp_path / "broken.json"), "--cable", "usb-6mm"]) == 2
    task = _task_file(tmp_path, line_task().to_dict())
    assert main(["plan", "--task", task, "--cable", "usb-6mm", "--plot", str(tmp_path / "top.jpg")]) == 2
    assert main(["plan", "--task", task, "--cable", "usb-6mm", "--plot", str(tmp_path / "no" / "top.png")]) == 2
    lines = capsys.readouterr().err.splitlines()
    assert len(lines) == 4 and all(line.startswith("nailkit plan: error:") for line in lines)
