#!/usr/bin/python3
"""A mutation test of the shipped scenarios (issue 13): damage them the way a careless edit, a
bad merge or a corrupted file would, run `trackbench run` on each damaged copy, and check what the
user meets.

Mutations, drawn deterministically from --seed over scenarios/**/*.yaml and models/motor_paper.yaml
(a motor file is run through scenarios/paper/circle_polar.yaml with --set motor.model=):
  delete      a key and its value
  duplicate   a key (the copy right after the original)
  type        a value replaced by one of another type: a string, a quoted number, a list, a
              mapping, null, a boolean
  extreme     a scalar replaced by 1e308, +-1e300 (issue 19: far past every stated limit), nan, inf,
              -inf, 0, -1, huge integers, denormals (5e-324, 4e-320)
  empty       the whole file emptied
  truncate    the file cut at a random byte

Each case runs in a fresh folder with a fresh --out, a short duration (--set duration_s=0.3, left
out when the mutation is on duration_s itself) and a time limit. It must end with:
  0  the damaged file is still a valid scenario: it ran, metrics.json says "completed";
  2  refused: stderr is one line "FILE:LINE: key: message" naming the damaged file (a YAML syntax
     error has no key: "FILE:LINE: malformed YAML: ..."), and nothing at all was written;
  3  only for the HIL scenarios: the board cannot be armed (there is none; every HIL run gets
     --set hil.board_port= a local port that nothing answers, so no real or emulated board on
     this machine is ever reached);
  4  an accepted extreme value drove the run non-finite (README, "Exit codes"): a documented
     outcome, not a crash, so it is allowed, with metrics.json's status non_finite or
     controller_error and the tick in the message; they are listed in the summary.
A signal, a time-out, any other exit code, a message of another form or a file written by a
refused run is a failure. Exit status: 0 when every case held, 1 otherwise (each failure printed
with what reproduces it).
"""
import argparse
import concurrent.futures
import json
import os
import random
import re
import shutil
import signal
import socket
import subprocess
import sys
import time

try:
    import yaml
except ImportError:
    print("scenario_mutations: needs PyYAML for /usr/bin/python3 (Debian's python3-yaml; scripts/setup installs it)")
    sys.exit(1)

EXTREMES = ["1e308", "-1e308", "1e300", "-1e300", ".nan", "nan", ".inf", "-.inf", "inf", "0", "-1", "0.0", "-0.0",
            "1e400", "5e-324", "4e-320", "99999999999999999999999999", "9223372036854775807",
            "-9223372036854775808", "4294967296", "2147483648"]
TYPE_SWAPS = ["'abc'", "''", "[1, 2]", "[]", "{a: 1}", "{}", "~", "true", "[[1, 2], [3]]"]
OVERRIDDEN_KEYS = {"duration_s"}  # --set duration_s=0.3 unless the mutation is on it


def nodes_of(node, path=""):
    """Yields (kind, path, node, parent, key_node) for every mapping pair and sequence item."""
    if isinstance(node, yaml.MappingNode):
        for k, v in node.value:
            key = k.value if isinstance(k, yaml.ScalarNode) else "?"
            p = key if not path else path + "." + key
            yield ("pair", p, v, node, k)
            yield from nodes_of(v, p)
    elif isinstance(node, yaml.SequenceNode):
        for i, v in enumerate(node.value):
            p = "%s[%d]" % (path, i)
            yield ("item", p, v, node, None)
            yield from nodes_of(v, p)


def line_start(text, index):
    return text.rfind("\n", 0, index) + 1


def line_end(text, index):
    e = text.find("\n", index)
    return len(text) if e < 0 else e + 1


def value_end(text, v):
    """End index of a value's text. A block collection's end mark sits on the next token (the next
    key, at the start of its line after the indentation): the value ends at that line's start."""
    end = v.end_mark.index
    if isinstance(v, (yaml.MappingNode, yaml.SequenceNode)) and not v.flow_style and end < len(text):
        return line_start(text, end)
    return end


def pair_span(text, k, v, parent):
    """(start, end) of a key: value pair's text, with the separator of a flow mapping."""
    if parent.flow_style:
        start, end = k.start_mark.index, v.end_mark.index
        rest = text[end:]
        m = re.match(r"\s*,\s*", rest)
        if m:
            return start, end + m.end()
        before = text[:start]
        m = re.search(r",\s*$", before)
        if m:
            return m.start(), end
        return start, end
    start = k.start_mark.index
    if text[line_start(text, start):start].strip() == "":
        start = line_start(text, start)
    end = value_end(text, v)
    if isinstance(v, yaml.ScalarNode) or v.flow_style:
        end = line_end(text, end)
    return start, end


_composed = {}


def mutate(text, rng):
    """Returns (kind, target, new_text) or None when the file offers no site for the kind drawn."""
    if text not in _composed:
        _composed[text] = yaml.compose(text, Loader=yaml.SafeLoader)
    root = _composed[text]
    sites = list(nodes_of(root)) if root is not None else []
    pairs = [s for s in sites if s[0] == "pair"]
    scalars = [s for s in sites if isinstance(s[2], yaml.ScalarNode)]
    kind = rng.choices(["delete", "duplicate", "type", "extreme", "empty", "truncate"],
                       weights=[20, 15, 25, 30, 2, 8])[0]
    if kind == "empty":
        return kind, "", ""
    if kind == "truncate":
        cut = rng.randrange(0, len(text))
        return kind, "at byte %d" % cut, text[:cut]
    if kind == "delete":
        if not pairs:
            return None
        _, path, v, parent, k = rng.choice(pairs)
        s, e = pair_span(text, k, v, parent)
        return kind, path, text[:s] + text[e:]
    if kind == "duplicate":
        if not pairs:
            return None
        _, path, v, parent, k = rng.choice(pairs)
        if parent.flow_style:
            piece = text[k.start_mark.index:v.end_mark.index]
            at = v.end_mark.index
            return kind, path, text[:at] + ", " + piece + text[at:]
        _, e = pair_span(text, k, v, parent)
        # the key at its column, whatever precedes it on its line ("  " or "- ")
        piece = " " * k.start_mark.column + text[k.start_mark.index:e]
        if not piece.endswith("\n"):
            piece += "\n"
        return kind, path, text[:e] + piece + text[e:]
    if kind == "type":
        candidates = [s for s in sites if s[0] in ("pair", "item")]
        if not candidates:
            return None
        _, path, v, parent, _ = rng.choice(candidates)
        swaps = list(TYPE_SWAPS)
        if isinstance(v, yaml.ScalarNode) and re.match(r"^-?[0-9.][0-9.e+-]*$", v.value):
            swaps.append("'%s'" % v.value)  # the same number, quoted
        new = rng.choice(swaps)
        s = v.start_mark.index
        e = value_end(text, v)
        if not isinstance(v, yaml.ScalarNode) and not v.flow_style:
            e = e - 1 if e > s and text[e - 1] == "\n" else e
        return kind, "%s = %s" % (path, new), text[:s] + new + text[e:]
    # extreme
    if not scalars:
        return None
    _, path, v, parent, _ = rng.choice(scalars)
    new = rng.choice(EXTREMES)
    s, e = v.start_mark.index, v.end_mark.index
    return "extreme", "%s = %s" % (path, new), text[:s] + new + text[e:]


def first_entry(text):
    """The first compare entry's name, as `trackbench run --entry` needs it, or None."""
    try:
        doc = yaml.safe_load(text)
    except yaml.YAMLError:
        return None
    if not isinstance(doc, dict) or not isinstance(doc.get("compare"), list):
        return None
    for e in doc["compare"]:
        if isinstance(e, dict) and isinstance(e.get("name"), str) and e["name"]:
            return e["name"]
    return None


def free_udp_port():
    """A local UDP port that nothing listens on (bound, then closed)."""
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()
    return port


MESSAGE = re.compile(r"^(?P<file>[^:\n]+):(?P<line>[0-9]+): (?P<rest>.+)$")
# "(top level)" is the key the loader names when the file as a whole is not a mapping of sections.
KEY = re.compile(r"^([A-Za-z0-9_\[\].-]+|\(top level\)): ")
KEYLESS = ("malformed YAML", "a second YAML document")
# sim/scenario.h: an error in an override is "--set key=value: key.path: ..."; --entry names itself.
COMMAND_LINE = re.compile(r"^(--set [^:\n]+: [A-Za-z0-9_\[\].-]+: |--entry [^:\n]+: ).+$")


def check_case(case, args):
    """Runs one case; returns (case, outcome, problem or None)."""
    folder = case["folder"]
    os.makedirs(folder)
    target = os.path.join(folder, case["name"])
    with open(target, "w", encoding="utf-8", newline="") as f:
        f.write(case["text"])
    out = os.path.join(folder, "out")
    cmd = [args.trackbench, "run"]
    if case["is_motor"]:
        cmd += [os.path.join(args.source, "scenarios/paper/circle_polar.yaml"), "--set", "motor.model=" + target]
    else:
        cmd += [target]
    cmd += ["--out", out, "--quiet"]
    if not case["duration_mutated"]:
        cmd += ["--set", "duration_s=0.3"]
    if case["is_hil"]:
        cmd += ["--set", "hil.board_port=%d" % case["port"]]
    if case["entry"]:
        cmd += ["--entry", case["entry"]]
    if case["duration_mutated"]:
        # the mutated duration is kept (up to the 86400 s the schema allows; deleted: the 60 s
        # default): one physics step of one solver iteration per tick keeps such a run short
        cmd += ["--set", "physics.substeps=1", "--set", "physics.solver_iterations=1"]
    case["cmd"] = cmd
    # a refusal may name the damaged file, or for a motor file the scenario that uses it (its
    # motor.* keys, or the inner loop designed from the model)
    case["files"] = {os.path.realpath(target)} | ({os.path.realpath(cmd[2])} if case["is_motor"] else set())
    try:
        p = subprocess.run(cmd, cwd=folder, stdin=subprocess.DEVNULL, capture_output=True, text=True,
                           errors="replace", timeout=args.timeout)
    except subprocess.TimeoutExpired:
        return case, "timeout", "no exit within %g s (a hang)" % args.timeout
    code = p.returncode
    stderr = p.stderr.strip("\n")
    case["stderr"] = stderr
    if code < 0:
        return case, "signal", "killed by signal %d (%s)" % (-code, signal.Signals(-code).name)
    if code == 0:
        status = read_status(out)
        if status != "completed":
            return case, "0", "exit 0 but metrics.json status is %r" % status
        return case, "0", None
    if code == 2:
        lines = [l for l in stderr.split("\n") if l.strip()]
        written = sorted(set(os.listdir(folder)) - {case["name"]})
        if written:
            return case, "2", "refused (exit 2) but wrote %s" % ", ".join(written)
        if len(lines) != 1:
            return case, "2", "exit 2 with %d lines on stderr instead of one" % len(lines)
        if COMMAND_LINE.match(lines[0]):
            return case, "2", None  # blames the --set or --entry given (e.g. an entry the cut file lost)
        m = MESSAGE.match(lines[0])
        if not m or os.path.realpath(m.group("file")) not in case["files"]:
            return case, "2", "exit 2 without 'FILE:LINE: key: ' naming %s" % case["name"]
        rest = m.group("rest")
        if not KEY.match(rest) and not rest.startswith(KEYLESS):
            return case, "2", "exit 2: 'FILE:LINE: ' but no 'key: ' after it"
        return case, "2", None
    if code == 3:
        if not case["is_hil"]:
            return case, "3", "exit 3 (HIL) from a scenario that has no hil: section"
        return case, "3", None
    if code == 4:
        status = read_status(out)
        if status not in ("non_finite", "controller_error"):
            return case, "4", "exit 4 but metrics.json status is %r" % status
        if "tick" not in stderr:
            return case, "4", "exit 4 without the tick in the message"
        return case, "4", None
    return case, str(code), "exit code %d is none of 0, 2, 3, 4" % code


def read_status(out):
    try:
        with open(os.path.join(out, "metrics.json"), encoding="utf-8") as f:
            return json.load(f).get("status")
    except (OSError, ValueError):
        return None


def shipped_files(source):
    files = []
    for d, _, names in os.walk(os.path.join(source, "scenarios")):
        files += [os.path.join(d, n) for n in names if n.endswith(".yaml")]
    files.sort()
    files.append(os.path.join(source, "models/motor_paper.yaml"))
    return files


def runs_hil(text):
    """Whether a shipped file talks to a board: a top-level hil: section whose mode is not off
    (scenarios/hil/ and the identification scenario that runs the plant on the board)."""
    section = re.search(r"^hil:(.*(?:\n[ \t]+.*)*)", text, re.M)
    if not section:
        return False
    mode = re.search(r"\bmode:\s*([A-Za-z_]+)", section.group(1))
    return bool(mode) and mode.group(1) != "off"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--trackbench", required=True)
    ap.add_argument("--source", required=True, help="the source tree (scenarios/, models/)")
    ap.add_argument("--work", required=True, help="a folder for the cases (emptied first)")
    ap.add_argument("--count", type=int, default=300)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 2)
    ap.add_argument("--timeout", type=float, default=30.0, help="seconds per case (a loaded machine is slow)")
    ap.add_argument("--keep", action="store_true", help="keep the case folders")
    args = ap.parse_args()
    args.trackbench, args.source, args.work = (os.path.abspath(p) for p in (args.trackbench, args.source, args.work))

    rng = random.Random(args.seed)
    files = shipped_files(args.source)
    texts = {f: open(f, encoding="utf-8").read() for f in files}
    shutil.rmtree(args.work, ignore_errors=True)
    os.makedirs(args.work)
    port = free_udp_port()

    cases = []
    while len(cases) < args.count:
        f = rng.choice(files)
        m = mutate(texts[f], rng)
        if m is None:
            continue
        kind, what, text = m
        rel = os.path.relpath(f, args.source)
        is_motor = rel.startswith("models/")
        cases.append({
            "index": len(cases), "source": rel, "kind": kind, "what": what, "text": text,
            "name": os.path.basename(f),
            "folder": os.path.join(args.work, "case_%04d" % len(cases)),
            "is_motor": is_motor,
            "is_hil": runs_hil(texts[f]),
            "duration_mutated": not is_motor and what.split(" ")[0] in OVERRIDDEN_KEYS,
            "entry": None if is_motor else first_entry(text) or (first_entry(texts[f]) if kind == "truncate" else None),
            "port": port,
        })

    started = time.monotonic()
    results = []
    with concurrent.futures.ThreadPoolExecutor(max_workers=args.jobs) as pool:
        for r in pool.map(lambda c: check_case(c, args), cases):
            results.append(r)
    elapsed = time.monotonic() - started

    by_code, by_kind, failures, fours = {}, {}, [], []
    for case, outcome, problem in results:
        by_code[outcome] = by_code.get(outcome, 0) + 1
        by_kind.setdefault(case["kind"], {}).setdefault(outcome, 0)
        by_kind[case["kind"]][outcome] += 1
        if problem:
            failures.append((case, problem))
        elif outcome == "4":
            fours.append(case)
    print("scenario mutations: %d cases from %d files (seed %d) in %.1f s, %d jobs" %
          (len(results), len(files), args.seed, elapsed, args.jobs))
    print("  exit codes: " + ", ".join("%s: %d" % (k, by_code[k]) for k in sorted(by_code)))
    for kind in sorted(by_kind):
        print("  %-10s " % kind + ", ".join("%s: %d" % (k, v) for k, v in sorted(by_kind[kind].items())))
    for case in fours:
        print("  exit 4 (allowed): %s %s %s: %s" % (case["source"], case["kind"], case["what"],
                                                   case["stderr"].split("\n")[-1][:160]))
    for case, problem in failures:
        print("FAIL case %d: %s, %s %s: %s" % (case["index"], case["source"], case["kind"], case["what"], problem))
        print("     run: (cd %s && %s)" % (case["folder"], " ".join(case.get("cmd", []))))
        if case.get("stderr"):
            for line in case["stderr"].split("\n")[-5:]:
                print("     stderr: " + line[:300])
    if not failures and not args.keep:
        shutil.rmtree(args.work, ignore_errors=True)
    print("scenario mutations: %d failures" % len(failures))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
