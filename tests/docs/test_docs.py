"""The documentation is tested like the code.

- The generated reference pages (docs/reference/) equal what `roverloop docs PAGE` writes now.
- Every shell or Python block that a page marks as runnable (a `<!-- runnable -->` line right
  before the fence) runs in a scratch folder and exits 0 (Python blocks with Debian's python3).
  The blocks of one page run in order in one folder.
- Every `--option` given to a `roverloop` command in any shell block of the pages exists in that
  command's `--help`.

Environment: ROVERLOOP_BINARY (the built binary) and ROVERLOOP_SOURCE_DIR (the repository).
"""

import functools
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

SOURCE = Path(os.environ.get("ROVERLOOP_SOURCE_DIR", Path(__file__).resolve().parents[2]))
BINARY = Path(os.environ.get("ROVERLOOP_BINARY", SOURCE / "build" / "roverloop"))
PAGES = [SOURCE / "README.md"] + sorted((SOURCE / "docs").glob("*.md"))
MARK = "<!-- runnable -->"
# what a runnable block may use, linked into its scratch folder
LINKED = ["scenarios", "tests", "tools", "examples", "assets"]
BLOCK_TIMEOUT_S = 900


FENCE = r"^```(sh|bash|python)\s*$"


def code_blocks(page):
    """(line number, runnable, text, language) of each ```sh, ```bash or ```python block."""
    lines = page.read_text().splitlines()
    blocks, i = [], 0
    while i < len(lines):
        fence = re.match(FENCE, lines[i])
        if not fence:
            i += 1
            continue
        previous = next((l for l in reversed(lines[:i]) if l.strip()), "")
        start = i + 1
        i = start
        while i < len(lines) and not lines[i].startswith("```"):
            i += 1
        text = "\n".join(lines[start:i]) + "\n"
        blocks.append((start, previous.strip() == MARK, text, fence.group(1)))
        i += 1
    return blocks


def shell_blocks(page):
    """(line number, runnable, text) of each shell block."""
    return [(n, r, t) for n, r, t, lang in code_blocks(page) if lang != "python"]


def rel(page):
    return str(page.relative_to(SOURCE))


@pytest.mark.parametrize("page", ["scenario", "cli"])
def test_reference_page_is_current(page):
    committed = SOURCE / "docs" / "reference" / f"{page}.md"
    now = subprocess.run([BINARY, "docs", page], capture_output=True, text=True, check=True).stdout
    assert committed.exists(), f"{rel(committed)} is missing"
    assert committed.read_text() == now, (
        f"{rel(committed)} is stale: regenerate it with "
        f"./build/roverloop docs {page} > docs/reference/{page}.md"
    )


def test_marks_sit_on_shell_blocks():
    """A mark that is not right before a shell fence would silently run nothing."""
    for page in PAGES:
        lines = page.read_text().splitlines()
        for n, line in enumerate(lines):
            if line.strip() != MARK:
                continue
            following = next((l for l in lines[n + 1 :] if l.strip()), "")
            assert re.match(FENCE, following), (
                f"{rel(page)}:{n + 1}: {MARK} is not followed by a ```sh or ```python block"
            )


RUNNABLE_PAGES = [p for p in PAGES if any(r for _, r, _, _ in code_blocks(p))]


@pytest.mark.parametrize("page", RUNNABLE_PAGES, ids=rel)
def test_runnable_blocks_run(page, tmp_path):
    (tmp_path / "build").mkdir()
    (tmp_path / "build" / "roverloop").symlink_to(BINARY)
    for name in LINKED:
        (tmp_path / name).symlink_to(SOURCE / name)
    env = dict(os.environ, DISPLAY="")
    # the Python of the test (Debian's, with OpenCV and NumPy) is the python3 of the blocks
    env["PATH"] = str(Path(sys.executable).parent) + os.pathsep + env.get("PATH", "")
    env.setdefault("MPLBACKEND", "Agg")  # matplotlib without a display
    for line, runnable, text, lang in code_blocks(page):
        if not runnable:
            continue
        shell = ["python3", "-c"] if lang == "python" else ["bash", "-euo", "pipefail", "-c"]
        done = subprocess.run(
            shell + [text],
            cwd=tmp_path,
            env=env,
            capture_output=True,
            text=True,
            timeout=BLOCK_TIMEOUT_S,
        )
        assert done.returncode == 0, (
            f"{rel(page)}:{line}: the block exited with {done.returncode}\n{text}\n"
            f"--- stdout (end)\n{done.stdout[-3000:]}\n--- stderr (end)\n{done.stderr[-3000:]}"
        )


@functools.lru_cache(maxsize=None)
def help_text(command):
    args = [str(BINARY)] + command.split() + ["--help"]
    done = subprocess.run(args, capture_output=True, text=True)
    assert done.returncode == 0, f"roverloop {command} --help failed: {done.stderr}"
    return done.stdout


def documented_invocations(text):
    """(command, [--options]) of each roverloop invocation in a shell block."""
    text = text.replace("\\\n", " ")
    found = []
    for line in text.splitlines():
        line = line.split(" #")[0]
        for segment in re.split(r"\|\||&&|[|;]", line):
            words = [w.strip("\"'") for w in segment.split()]
            for i, w in enumerate(words):
                if not (w == "roverloop" or w.endswith("build/roverloop")):
                    continue
                rest = words[i + 1 :]
                if not rest or rest[0].startswith("-"):
                    command = ""
                elif rest[0] == "sweep" and len(rest) > 1 and rest[1] == "merge":
                    command = "sweep merge"
                else:
                    command = rest[0]
                options = [re.sub(r"=.*", "", r) for r in rest if r.startswith("--")]
                found.append((command, options))
                break
    return found


def test_documented_options_exist():
    missing = []
    for page in PAGES:
        for line, _, text in shell_blocks(page):
            for command, options in documented_invocations(text):
                if re.search(r"[$\"'{]", command):
                    continue  # a command built by the shell, not a literal one
                commands = help_text("").split("Subcommands:")[-1]
                if command and not re.search(rf"^\s+{command.split()[0]}\s", commands, re.M):
                    missing.append(f"{rel(page)}:{line}: no command 'roverloop {command}'")
                    continue
                helptext = help_text(command)
                for option in options:
                    if not re.search(rf"(^|[\s,]){re.escape(option)}\b", helptext):
                        missing.append(f"{rel(page)}:{line}: roverloop {command} has no {option}")
    assert not missing, "documented options that do not exist:\n" + "\n".join(missing)
