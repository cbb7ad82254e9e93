"""Every ``clayflow ...`` command of README.md and docs/*.md runs (issue 16).

The commands are read from the documents themselves: every line of a ``` code block and every
inline `code` span that starts with ``clayflow`` (line continuations joined, ``#`` comments
dropped), so a command added to the docs is run here without anyone listing it. Each document
is followed like a user would: its commands run in document order in one scratch folder of its
own (a command that needs an earlier one's run folder finds it there), through the CLI's
``main`` in-process (real LAMMPS), and each must exit 0, or the code the document says it
returns (``EXPECTED_EXIT``). Parse errors and refused input (2), LAMMPS failures (3) and
calibrations that miss their target (4) all fail the test.

What is not run as written is listed here, each with its reason:

- ``QUICK``: options appended to expensive commands so they run on a small scene; an option
  the command already sets is kept (the document's own choice is what is checked);
- ``PARSE_ONLY``: commands too long for CI even on a small scene: their options are parsed and
  their protocols built and checked (``check()``), no LAMMPS;
- ``PLACEHOLDERS``: text that is not a runnable command (syntax summaries, ``...``), with what
  is run in its place, if anything;
- figures meant for ``docs/images/`` are written into the scratch folder; a ``my-curve.csv``
  target (the user's file, ``h_um, force_nN``) is written from the Fig. 5b shape target.

A new command that is none of these is run as written; one that the table cannot shrink enough
shows here as a slow test, never as a silently skipped one.
"""

from __future__ import annotations

import contextlib
import io
import re
import shlex
import shutil
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCUMENTS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]

#: the small scenes: command prefix -> (options appended unless the command sets them itself,
#: options that replace the command's own); the longest matching prefix wins, a command of a
#: prefix not listed runs as written
QUICK = {
    # 0.6 and 0.3 um platelets (reproduce --quick's approach scene) at two rotations unless the
    # command names its own: the same protocol, interaction, method choice and law, 1/11 of
    # the spheres and at most 1/4 of the cases
    "approach": ([("--rotations", "0,30")], [("--big-diameter", "0.6"),
                                             ("--small-diameter", "0.3")]),
    # the same, one rotation and a shorter drive: the dynamic path (drive, sampling, analysis)
    # is what the command shows, not the converged curve
    "approach --method dynamic": ([("--rotations", "0")], [
        ("--big-diameter", "0.6"), ("--small-diameter", "0.3"), ("--steps", "2000")]),
    # (calibrate normal runs as written, on the default scene: on a small one the cases differ
    # more and the held-out error misses the tolerance, 4.4 % of max |F| for the Fig. 5b shape,
    # so a small scene would not say whether the documented calibration reaches its target)
    # reproduce --quick's shear scene: 0.6 and 0.2 um platelets, loads 0, 1, 2 nN (loads scale
    # with the overlap area: -10..40 nN would tear or crush the small pair), a travel of
    # 0.03 um; the tangential law, backend, direction and the calibration's search unchanged
    "shear": ([], [("--big-diameter", "0.6"), ("--small-diameter", "0.2"), ("--loads", "0,1,2"),
                   ("--travel", "0.03")]),
    "calibrate friction": ([], [("--big-diameter", "0.6"), ("--small-diameter", "0.2"),
                                ("--loads", "0,1,2"), ("--travel", "0.03")]),
    # the small scene of tests/test_coarse.py: 0.3 and 0.2 um platelets (seeds 11, 12), six
    # face-face rotations, face-face and edge-face, a 4-platelet cost assembly; factor 1.25, as
    # at 1.5 a 0.2 um platelet keeps 37 spheres and misses face-face by 17 % held out, so the
    # small scene coarsens less; the tolerances as measured there (0.032 and 0.092; seeds 1 and
    # 2 gave 0.072 on face-face: so few spheres make a small scene's error a draw)
    "calibrate coarse": ([], [("--big-diameter", "0.3"), ("--small-diameter", "0.2"),
                              ("--big-seed", "11"), ("--small-seed", "12"),
                              ("--factor", "1.25"), ("--rotations", "0,30,60,90,120,150"),
                              ("--interactions", "face-face,edge-face"), ("--cost-platelets", "4"),
                              ("--tolerance", "face-face=0.05"), ("--tolerance", "edge-face=0.3")]),
    # the chart's settings and reference, or the repeatability map, on the approach's small
    # scene at one rotation
    "tradeoff": ([], [("--big-diameter", "0.6"), ("--small-diameter", "0.3"),
                      ("--rotations", "30")]),
    # 12 platelets instead of 200: the same diameter distribution, box, walls, aspect, solids
    # fraction and builder
    "assembly build": ([], [("--platelets", "12")]),
    # short runs: every run protocol, its deck, checkpoints, MPI and analysis, not a settled
    # state
    "assembly run": ([], [("--steps", "300")]),
    # the stages set the oedometer's run length: 300 steps per stage (checked every 50), so
    # every stage runs, servos and is judged; on the 12-platelet bed most end unsettled (flagged)
    "assembly run oedometer": ([], [("--stage-max-steps", "300"), ("--check-every", "50")]),
}

#: commands run as option parsing and protocol checks only, and why
PARSE_ONLY = {
    "clayflow reproduce": "the paper study on the default scene: 77 s on two workers, and it "
                          "must not run in CI; its --quick form is a placeholder below",
    # a strength target (nN) is the default scene's: a small scene cannot reach it with
    # mu_p = 0.2 (its strength scales with the overlap area), the default scene takes 60 s
    # (6 shear envelopes, benchmarks/results/shear_plan.md)
    "clayflow calibrate friction --target-mu 0.2 --target-strength 25 --tangential coulomb "
    "--tangential-backend plugin": "a strength calibration on the default scene (60 s)",
    "clayflow calibrate friction --target-mu 0.2 --target-strength 20 --name mu-fs0":
        "a strength calibration on the default scene (60 s)",
}

#: text that reads like a command but is not one: text -> (reason, the command run instead)
PLACEHOLDERS = {
    "clayflow reproduce [--quick] [--jobs 2] [--no-shear | --no-approach] [--no-methods] "
    "[--paper-settings]": ("a syntax summary of reproduce's options", None),
    "clayflow assembly run <name>": ("the form of every assembly run command; each is run "
                                     "where the docs show it", None),
    "clayflow assembly run compress-1d --from bed-settled ... --np 2":
        ("'...' stands for the options of the line above it",
         "clayflow assembly run compress-1d --from bed-settled --strain-rate -0.035 "
         "--stop-stress 30 --name oedo-np2 --np 2"),
    "clayflow calibrate normal --interaction face-face | edge-face | edge-edge":
        ("the three interactions of a recalibration at another spacing that the text says was "
         "not run; face-face and edge-face calibrations run from docs/calibration.md", None),
}

#: commands whose prerequisite the document shows later or not at all: text -> the commands
#: run first (as the docs write them; QUICK applies)
PREREQUISITES = {
    "clayflow picture assembly runs/cube --out docs/images/assembly.png":
        ["clayflow assembly build --platelets 200 --box periodic --name cube"],  # README, below
}

#: exit codes the documents say a command returns (none today)
EXPECTED_EXIT: dict[str, int] = {}


def documented_commands(path: Path) -> list[tuple[int, str]]:
    """(line, command, "block" or "inline") of every ``clayflow`` command of one document, in
    document order."""
    lines = path.read_text().splitlines()
    found, in_block, i, prose = [], False, 0, []
    while i < len(lines):
        line = lines[i]
        if line.lstrip().startswith("```"):
            in_block = not in_block
            prose.append("")
        elif in_block:
            start, text = i + 1, line.strip()
            prose.append("")
            while text.endswith("\\") and i + 1 < len(lines):
                i += 1
                text = text[:-1].rstrip() + " " + lines[i].strip()
                prose.append("")
            for part in re.split(r"&&|;", _drop_comment(text)):
                words = part.split()
                if words and (words[0] == "clayflow" or words[0].endswith("/clayflow")):
                    found.append((start, " ".join(["clayflow", *words[1:]]), "block"))
        else:
            prose.append(line)
        i += 1
    text = "\n".join(prose)
    for m in re.finditer(r"`([^`]+)`", text):
        span = " ".join(m.group(1).split())
        if span.startswith("clayflow "):
            found.append((text.count("\n", 0, m.start()) + 1, span, "inline"))
    return sorted(found, key=lambda x: x[0])


def _drop_comment(text: str) -> str:
    """A shell line without its comment (a # that starts a word)."""
    return re.split(r"(?:^|\s)#", text, maxsplit=1)[0].strip()


def quick_argv(argv: list[str]) -> tuple[list[str], str | None]:
    """The command with its QUICK options and the prefix used."""
    words = " ".join(argv)
    prefix = max((p for p in QUICK if words == p or words.startswith(p + " ")), key=len,
                 default=None)
    if prefix is None:
        return list(argv), None
    fill, replace = QUICK[prefix]
    given = {a.split("=")[0] for a in argv if a.startswith("--")}
    out = list(argv)
    for opt, value in fill:
        if opt not in given:
            out += [opt, value]
    for opt, value in replace:  # argparse keeps the last value given
        out += [f"{opt}={value}"]
    return out, prefix


def _main(argv: list[str]) -> tuple[int, str]:
    from clayflow.cli.main import main

    buf = io.StringIO()
    with contextlib.redirect_stdout(buf), contextlib.redirect_stderr(buf):
        try:
            code = main(argv)
        except SystemExit as exc:  # argparse
            code = exc.code if isinstance(exc.code, int) else 2
    return code, buf.getvalue()


def _parse_and_check(argv: list[str]) -> tuple[int, str]:
    """Option parsing and the protocols' own checks, no LAMMPS (PARSE_ONLY)."""
    from clayflow.cli.main import build_parser
    from clayflow.errors import ClayflowError

    buf = io.StringIO()
    with contextlib.redirect_stdout(buf), contextlib.redirect_stderr(buf):
        try:
            args = build_parser().parse_args(argv)
        except SystemExit as exc:
            return (exc.code if isinstance(exc.code, int) else 2), buf.getvalue()
    if argv[:2] == ["calibrate", "friction"]:
        return _check_friction(args)
    assert argv[0] == "reproduce", f"no parse-only check for {argv}"
    from clayflow.campaigns.study import quick_protocols
    from clayflow.protocols.pair.approach import ApproachProtocol
    from clayflow.protocols.pair.shear import ShearProtocol

    try:
        if args.no_shear and args.no_approach:
            return 2, "--no-shear with --no-approach"
        protocols = quick_protocols() if args.quick else (ApproachProtocol(), ShearProtocol())
        for protocol in protocols:
            protocol.check()
    except ClayflowError as exc:
        return 2, str(exc)
    return 0, ""


def _check_friction(args) -> tuple[int, str]:
    """What ``calibrate friction`` checks before its first run: the base shear protocol and
    the Coulomb trial at the top of the bracket (with an offset for a strength target)."""
    from dataclasses import replace

    from clayflow.cli import options
    from clayflow.errors import ClayflowError
    from clayflow.laws import DEFAULT_TANGENTIAL_STIFFNESS_NN_PER_UM, TangentialLaw

    try:
        base = options.shear(args)
        base.check()
        k_t = base.tangential.stiffness_nN_per_um if base.tangential.active \
            else DEFAULT_TANGENTIAL_STIFFNESS_NN_PER_UM
        backend = base.tangential_backend
        if args.target_strength is not None:
            if backend == "granular":
                return 2, "a strength target needs the plugin backend"
            backend = "plugin"
        offset = 0.0 if args.target_strength is None else 1e-3
        replace(base, tangential=TangentialLaw("coulomb", k_t, args.bracket[1], offset_nN=offset,
                                               tension=base.tangential.tension),
                tangential_backend=backend).check()
    except ClayflowError as exc:
        return 2, str(exc)
    return 0, ""


def _write_inputs(scratch: Path) -> None:
    """The files the documents' commands read: the example law and a user's target curve."""
    from clayflow.laws.targets import shape_target

    (scratch / "runs" / "examples").mkdir(parents=True)
    shutil.copy(ROOT / "runs" / "examples" / "deeper-well.csv", scratch / "runs" / "examples")
    shape_target().write_csv(scratch / "my-curve.csv")
    (scratch / "docs" / "images").mkdir(parents=True)


def _plan(path: Path, where: str) -> list[tuple[int, str, list[str] | None, str]]:
    """(line, text, argv to run or None, how) for the commands of a document found ``where``
    (in code blocks or inline)."""
    plan = []
    for line, text, found in documented_commands(path):
        if found != where:
            continue
        if text in PLACEHOLDERS:
            instead = PLACEHOLDERS[text][1]
            if instead is None:
                plan.append((line, text, None, "placeholder"))
                continue
            text = instead
        for before in PREREQUISITES.get(text, []):
            argv, prefix = quick_argv(shlex.split(before)[1:])
            plan.append((line, before, argv, "prerequisite, " + ("quick" if prefix else "full")))
        argv = shlex.split(text)[1:]
        if " ".join(["clayflow", *argv]) in PARSE_ONLY:
            plan.append((line, text, argv, "parse-only"))
            continue
        argv, prefix = quick_argv(argv)
        argv = [a.replace("docs/images/", "") for a in argv]  # figures go to the scratch folder
        plan.append((line, text, argv, "quick" if prefix else "full"))
    return plan


#: argv -> the run folders it wrote, of commands that passed in an earlier document's session
_DONE: dict[tuple, list[Path]] = {}


def _run(plan, name: str) -> list[str]:
    """Run the plan's commands in the current folder; the failures, described. A command that
    already passed, as written, in an earlier document's folder finds the run folders it wrote
    there copied here and resumes them (as a user rerunning it would)."""
    import time

    failures = []
    for line, text, argv, how in plan:
        if argv is None:
            continue
        runs = Path("runs")
        for folder in _DONE.get(tuple(argv), []):
            if not (runs / folder.name).exists():
                shutil.copytree(folder, runs / folder.name)
        before = set(runs.iterdir())
        start = time.perf_counter()
        code, output = _parse_and_check(argv) if how == "parse-only" else _main(argv)
        print(f"{time.perf_counter() - start:6.1f} s  exit {code}  {name}:{line} ({how}) "
              f"clayflow {' '.join(argv)}")
        expected = EXPECTED_EXIT.get(text, 0)
        if code != expected:
            tail = "\n    ".join(output.strip().splitlines()[-4:])
            failures.append(f"{name}:{line}: {text}\n  ran ({how}): clayflow "
                            f"{' '.join(argv)}\n  exit {code} (expected {expected})\n    {tail}")
        elif tuple(argv) not in _DONE:
            _DONE[tuple(argv)] = [p.resolve() for p in set(runs.iterdir()) - before]
    return failures


def test_every_command_is_found_and_accounted_for():
    """The extraction finds the commands of every document; each placeholder and parse-only
    entry still names a text the documents contain (no stale entries)."""
    texts = {t for path in DOCUMENTS for _, t, _ in documented_commands(path)}
    assert len(texts) > 50
    for text in (*PLACEHOLDERS, *PARSE_ONLY, *PREREQUISITES):
        assert text in texts, f"listed but no longer in the docs: {text}"
    for text in texts:
        assert not re.search(r"\.\.\.|<|\[|\|", text) or text in PLACEHOLDERS, \
            f"looks like a placeholder, list it in PLACEHOLDERS: {text}"


WITH_BLOCKS = [p for p in DOCUMENTS if any(f == "block" for *_, f in documented_commands(p))]


@pytest.mark.lammps
@pytest.mark.parametrize("path", WITH_BLOCKS, ids=[p.name for p in WITH_BLOCKS])
def test_the_code_blocks_run_in_document_order(path, tmp_path, monkeypatch):
    """A document's code blocks as a user session: one folder, document order (a command that
    needs an earlier one's run folder finds it; two commands that write one run folder with
    different inputs collide, as they would for the user)."""
    _write_inputs(tmp_path)
    monkeypatch.chdir(tmp_path)
    failures = _run(_plan(path, "block"), path.name)
    assert not failures, "\n".join(failures)


def _names_a_block_command(text: str) -> bool:
    """An inline span that is a command's name only (``clayflow tradeoff``, no options) where a
    code block shows that command with its options: the prose names it, the block runs it."""
    words = text.split()
    if any(w.startswith("-") for w in words):
        return False
    return any(t.split()[:len(words)] == words and t != text for p in DOCUMENTS
               for _, t, found in documented_commands(p) if found == "block")


@pytest.mark.lammps
def test_the_inline_commands_run(tmp_path, monkeypatch):
    """Every command quoted inline in the prose, each in a fresh folder; one that is also a
    code-block command (the same options) is run there, and each is run once."""
    in_blocks = {tuple(argv) for p in DOCUMENTS for *_, argv, _ in _plan(p, "block") if argv}
    seen, failures = set(), []
    for path in DOCUMENTS:
        for line, text, argv, how in _plan(path, "inline"):
            if argv is None or tuple(argv) in in_blocks or tuple(argv) in seen \
                    or _names_a_block_command(text):
                continue
            seen.add(tuple(argv))
            folder = tmp_path / f"{path.stem}-{line}"
            _write_inputs(folder)
            monkeypatch.chdir(folder)
            failures += _run([(line, text, argv, how)], path.name)
    assert not failures, "\n".join(failures)
