"""Random bytes and random mutations of the example URDF, joint_limits.yaml, TOML and JSON
problem files and a result JSON, fed to `Problem.from_robot`, `load_problem_file`,
`Result.from_json` and `hstraj solve`: each input ends in a value, an `HstrajError` (or the
OSError of a file that cannot be opened), or exit 2 with one line, within a second and
within 200 MB more memory than the process had.

The inputs are drawn in a child process (seeded: the same inputs every run) whose address
space is capped, so that an input that tries to take gigabytes fails there as a
MemoryError, reported as a failure, instead of exhausting the machine.
"""

import subprocess
import sys
from pathlib import Path

import pytest

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"

FUZZ = r"""
import io, json, random, resource, signal, sys, tempfile, time, traceback
from contextlib import redirect_stderr, redirect_stdout
from pathlib import Path

import numpy as np
import hstraj
import hstraj.cli
from hstraj import HstrajError
from hstraj._io import load_problem_file

EXAMPLES = Path(sys.argv[1])
COUNT = int(sys.argv[2])
rng = random.Random(17)
tmp = Path(tempfile.mkdtemp())
JOINTS = ["shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint", "wrist_1_joint", "wrist_2_joint",
          "wrist_3_joint"]
W = np.array([[0.0, -1.5708, 1.5708, -1.5708, -1.5708, 0.0], [0.6, -1.0, 1.6, -2.2, -1.5708, 0.6]])

paper = hstraj.paper_problem()
result_json = hstraj.solve(paper, method="hs", iterations=500, runs=2).to_json().encode()
SEEDS = {
    "urdf": (EXAMPLES / "ur5e.urdf").read_bytes(),
    "yaml": (EXAMPLES / "ur5e_joint_limits.yaml").read_bytes(),
    "toml": (EXAMPLES / "pick_and_place.toml").read_bytes(),
    "json": (EXAMPLES / "paper.json").read_bytes(),
    "result": result_json,
}
TOKENS = [b"&a ", b"*a", b"!!python/object:os.system", b"\xff", b"\x00", b"[" * 50, b"{", b"}", b'"', b"nan",
          b"inf", b"-1", b"1e308", b"true", b"<!ENTITY x 'y'>", b"&x;", b"<joint name='j'>", b"</robot>",
          b"!degrees ", b"0x10", b"1000", b"free_knots = 1", b'"runs": "x"', b"\n"]


def mutate(data: bytes) -> bytes:
    data = bytearray(data)
    for _ in range(rng.randint(1, 3)):
        kind = rng.random()
        at = rng.randrange(len(data) + 1)
        if kind < 0.3 and data:  # delete a run
            del data[at : at + rng.randint(1, 8)]
        elif kind < 0.55:  # insert a token
            data[at:at] = rng.choice(TOKENS)
        elif kind < 0.8 and data:  # replace a byte
            data[min(at, len(data) - 1)] = rng.randrange(256)
        elif data:  # duplicate a slice elsewhere
            start = rng.randrange(len(data))
            piece = bytes(data[start : start + rng.randint(1, 60)])
            data[at:at] = piece
    return bytes(data)


def draw(kind: str) -> bytes:
    if rng.random() < 0.15:
        return bytes(rng.randrange(256) for _ in range(rng.randint(0, 300)))
    return mutate(SEEDS[kind])


def write(data: bytes, suffix: str) -> Path:
    path = tmp / f"input{suffix}"
    path.write_bytes(data)
    return path


def cli_solve(path: Path) -> None:
    err = io.StringIO()
    with redirect_stderr(err), redirect_stdout(io.StringIO()):
        # Bounded: a mutation may ask for a long solve (200,000 iterations made 2e9), which
        # is not a failure; the limit keeps each input within its second.
        status = hstraj.cli.main(["solve", str(path), "--time-limit", "0.2", "--iterations", "2000"])
    text = err.getvalue()
    if status == 2 and text.count("\n") != 1:
        raise AssertionError(f"exit 2 with {text.count(chr(10))} lines: {text[:300]!r}")
    if status not in (0, 1, 2):
        raise AssertionError(f"exit {status}: {text[:300]!r}")


TARGETS = {
    "urdf": lambda path: hstraj.Problem.from_robot(W, JOINTS, urdf=path, max_jerk=15.0, max_acceleration=3.0),
    "yaml": lambda path: hstraj.Problem.from_robot(W, JOINTS, joint_limits=path, max_jerk=15.0),
    "toml": load_problem_file,
    "json": load_problem_file,
    "result": hstraj.Result.from_json,
    "cli-toml": cli_solve,
    "cli-json": cli_solve,
}
SUFFIX = {"urdf": ".urdf", "yaml": ".yaml", "toml": ".toml", "json": ".json", "result": ".json"}


def too_slow(signum, frame):
    raise TimeoutError("more than a second")


signal.signal(signal.SIGALRM, too_slow)
# 200 MB more address space than the process has now.
with open("/proc/self/statm") as f:
    pages = int(f.read().split()[0])
limit = pages * resource.getpagesize() + 200 * 1024 * 1024
resource.setrlimit(resource.RLIMIT_AS, (limit, limit))

failures = []
tried = 0
for name, target in TARGETS.items():
    seed_kind = name.split("-")[-1]
    for _ in range(COUNT):
        data = draw(seed_kind)
        path = write(data, SUFFIX[seed_kind])
        tried += 1
        began = time.perf_counter()
        signal.setitimer(signal.ITIMER_REAL, 1.0)
        try:
            target(path)
        except (HstrajError, OSError):
            pass
        except BaseException as err:  # noqa: BLE001 - every other outcome is a failure
            failures.append(f"{name}: {type(err).__name__}: {str(err)[:200]} <- {data[:120]!r}")
        finally:
            signal.setitimer(signal.ITIMER_REAL, 0)
        if time.perf_counter() - began > 1.0 and not failures[-1:]:
            failures.append(f"{name}: took {time.perf_counter() - began:.2f} s <- {data[:120]!r}")
print(tried, len(failures))
for line in failures[:20]:
    print(line)
"""


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="needs /proc and setrlimit")
def test_random_and_mutated_files_end_in_hstraj_errors_within_a_second_and_200_mb(tmp_path):
    script = tmp_path / "fuzz.py"
    script.write_text(FUZZ)
    done = subprocess.run(
        [sys.executable, str(script), str(EXAMPLES), "120"], capture_output=True, text=True, timeout=900
    )
    lines = done.stdout.splitlines()
    assert lines, done.stderr[-3000:]
    tried, failed = map(int, lines[0].split())
    assert tried == 7 * 120
    assert failed == 0, "\n".join(lines[1:])
