"""The examples of examples/python run (the rclpy sketch only compiles: ROS 2 is not in Debian bookworm)."""
import os
import py_compile
import subprocess
import sys


def example(source_dir, name):
    return os.path.join(source_dir, "examples", "python", name)


def test_closed_loop_agent(source_dir):
    for strategy in ("non-learner", "adaptive-learner"):
        out = subprocess.run([sys.executable, example(source_dir, "closed_loop_agent.py"), "--strategy", strategy],
                             capture_output=True, text=True, check=True).stdout
        lines = out.strip().splitlines()
        assert len(lines) == 41 and lines[0].startswith("site  1") and lines[-1].startswith(strategy)


def test_exp2_trust_figure(source_dir, tmp_path):
    png = tmp_path / "trust.png"
    out = subprocess.run([sys.executable, example(source_dir, "exp2_trust_figure.py"), "--participants", "6",
                          "--out", str(png)], capture_output=True, text=True, check=True).stdout
    assert "adaptive-learner: end-of-mission trust" in out
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        return
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_rclpy_sketch_compiles(source_dir, tmp_path):
    py_compile.compile(example(source_dir, "rclpy_node.py"), cfile=str(tmp_path / "rclpy_node.pyc"), doraise=True)


def test_dask_sweep(source_dir):
    out = subprocess.run([sys.executable, example(source_dir, "dask_sweep.py"), "--tasks", "3", "--replications", "2"],
                         capture_output=True, text=True, check=True).stdout
    assert "sweep: 18 cells in 3 shares; simulate: 72 mission rows" in out
    assert len(out.strip().splitlines()) == 2 + 18  # the title, the header, one power per cell
