"""Signals and ``emuscl run``, with real processes: SIGTERM at start-up, SIGTERM in the
run and a resume without ``--checkpoint-every``, SIGINT/SIGTERM in the final rewrite."""

from __future__ import annotations

import filecmp
import signal
import subprocess
import sys
import time
import warnings
from pathlib import Path

import pytest

from emuscl import cli
from emuscl.output import open_run

ROOT = Path(__file__).resolve().parents[1]
SOD = ROOT / "examples" / "verification" / "toro_1.toml"
FRAMES = 24
REFINE = "40"  # 4000 cells, about 5000 steps: long enough to be interrupted mid-run


def _emuscl(*args):
    return subprocess.Popen([sys.executable, "-m", "emuscl", *map(str, args)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


@pytest.fixture(scope="module")
def deck(tmp_path_factory) -> Path:
    frames = ", ".join(f"{0.01 * k:.2f}" for k in range(1, FRAMES + 1))
    path = tmp_path_factory.mktemp("deck") / "sod.toml"
    path.write_text(SOD.read_text().replace("t_end = 0.25", f"t_end = 0.25\nframes = [{frames}]"))
    return path


@pytest.fixture(scope="module")
def reference(deck) -> Path:
    """The uninterrupted run."""
    out = deck.parent / "reference.nc"
    assert cli.main(["run", str(deck), "-o", str(out), "--quiet", "--refine", REFINE]) == 0
    return out


def _one_line(err: str) -> str:
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in err, err
    return lines[0]


def _wait(proc, ready, timeout=120.0, pause=0.002) -> bool:
    start = time.time()
    while proc.poll() is None and time.time() - start < timeout:
        if ready():
            return True
        time.sleep(pause)
    return False


def _has_loaded_numpy(pid: int) -> bool:
    """The library is being imported: the CLI has parsed its arguments."""
    try:
        return "_multiarray_umath" in Path(f"/proc/{pid}/maps").read_text()
    except OSError:
        return False


def test_sigterm_while_starting_is_one_line_and_130(deck, tmp_path):
    proc = _emuscl("run", deck, "-o", tmp_path / "early.nc", "--quiet", "--refine", REFINE)
    assert _wait(proc, lambda: _has_loaded_numpy(proc.pid), pause=0.001)
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err
    assert _one_line(err).startswith("emuscl: ") and "interrupted" in err


def test_sigterm_inside_an_extension_import_is_still_an_interrupt(deck, tmp_path, monkeypatch,
                                                                  capsys):
    """A SIGTERM whose KeyboardInterrupt an extension module's import turns into its own
    ImportError (numpy's C init, for one) is reported as the interrupt it was: one line,
    130. Any other error after no signal still propagates."""
    import os

    def import_interrupted(command, args):
        try:
            os.kill(os.getpid(), signal.SIGTERM)
            time.sleep(1.0)
        except KeyboardInterrupt as exc:
            raise ImportError("Importing the numpy C-extensions failed.") from exc
        raise AssertionError("no KeyboardInterrupt from the SIGTERM")

    monkeypatch.setattr(cli, "_dispatch", import_interrupted)
    assert cli.main(["run", str(deck), "-o", str(tmp_path / "x.nc"), "--quiet"]) == 130
    err = capsys.readouterr().err
    assert err.strip() == "emuscl: interrupted (SIGTERM)"

    def plain_failure(command, args):
        raise ImportError("not an interrupt")

    monkeypatch.setattr(cli, "_dispatch", plain_failure)
    with pytest.raises(ImportError, match="not an interrupt"):
        cli.main(["run", str(deck), "-o", str(tmp_path / "y.nc"), "--quiet"])


def _steps_written(path: Path, minimum: int) -> bool:
    """The running file shows ``minimum`` step rows (a read in the middle of a write
    warns that the file is still in progress and shows the intact rows)."""
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            with open_run(path) as ds:
                return ds.sizes["t_step"] >= minimum
    except Exception:
        return False


def test_sigterm_in_the_run_then_resume_gives_the_uninterrupted_file(deck, reference, tmp_path):
    out = tmp_path / "resumed.nc"
    proc = _emuscl("run", deck, "-o", out, "--quiet", "--refine", REFINE)
    assert _wait(proc, lambda: _steps_written(out, 200), pause=0.05)
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err
    assert "interrupted at t =" in _one_line(err) and "--resume" in err
    with open_run(out) as ds:
        assert 2 <= ds.sizes["time"] < FRAMES + 2
    assert cli.main(["run", str(deck), "-o", str(out), "--quiet", "--refine", REFINE,
                     "--resume"]) == 0
    assert filecmp.cmp(reference, out, shallow=False)  # no stale checkpoint either


def _temporaries(directory: Path, name: str):
    return [p for p in directory.iterdir() if p.name.startswith(f".{name}.")
            and p.name.endswith(".tmp")]


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_a_signal_in_the_final_rewrite_lets_it_finish_with_exit_0(deck, reference, tmp_path,
                                                                   sig):
    out = tmp_path / "finished.nc"
    proc = _emuscl("run", deck, "-o", out, "--quiet", "--refine", REFINE)
    assert _wait(proc, lambda: _temporaries(tmp_path, out.name)), "the rewrite was not caught"
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 0, err
    assert err == ""
    assert filecmp.cmp(reference, out, shallow=False)
    assert not _temporaries(tmp_path, out.name)
