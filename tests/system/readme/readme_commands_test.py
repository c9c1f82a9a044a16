#!/usr/bin/python3
"""README.md's commands, checked against the built binaries (issue 17).

1. `rockex SUB --help` exits 0 for every subcommand `rockex --help` lists.
   Every command line in a README code block that runs a rockex binary
   (`rockex ...`, `build/bin/rockex ...`, `rockex-<service> ...`) names a
   binary that exists, a subcommand that exists (`--help` exits 0), and only
   flags that its `--help` (or the top-level one) lists.
2. The quick commands of "The command-line tool" run as written, with their
   placeholders filled in and [optional] parts dropped (then, for
   model-info, kept): `rockex train` on a 30-row CSV this test writes,
   `rockex model-info`, `rockex predict`, `rockex topics`, and
   `rockex echo TOPIC --rig R` with --timeout added (it waits for ever).
Exit 0 when all hold; otherwise every failure is printed and the exit is 1.
Environment: ROCKEX_BIN (binaries), ROCKEX_SOURCE (README), as ctest sets.
"""
import math
import os
import random
import re
import shlex
import subprocess
import sys
import tempfile

SOURCE = os.environ.get("ROCKEX_SOURCE", os.path.join(os.path.dirname(__file__), "..", "..", ".."))
BIN = os.environ.get("ROCKEX_BIN", os.path.join(os.getcwd(), "bin"))
README = os.path.join(SOURCE, "README.md")
DOMAIN = str(1 + os.getpid() % 200)  # private enough: topics and echo hear this test only
failures = []


def fail(what):
    failures.append(what)
    print("FAIL: " + what, flush=True)


def run(argv, cwd=None, timeout=60):
    env = dict(os.environ, ROCKEX_DOMAIN=DOMAIN, ROCKEX_LOG_LEVEL="warn")
    try:
        p = subprocess.run(argv, cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout)
        return p.returncode, p.stdout, p.stderr
    except subprocess.TimeoutExpired:
        return None, "", "timed out after %d s" % timeout


def code_blocks(text):
    """Lines of every ``` block, continuation lines (trailing \\) joined."""
    out, inside, pending = [], False, ""
    for line in text.splitlines():
        if line.startswith("```"):
            inside = not inside
            continue
        if not inside:
            continue
        if line.rstrip().endswith("\\"):
            pending += line.rstrip()[:-1] + " "
            continue
        out.append(pending + line)
        pending = ""
    return out


def commands(lines):
    """(binary, [subcommand alternatives], rest tokens, segment text) per rockex command in `lines`."""
    found = []
    for line in lines:
        line = re.sub(r"\s#.*$", "", line)  # trailing comment
        for seg in re.split(r"[;&]", line):
            seg = seg.strip()
            seg = re.sub(r"^(do|then)\s+", "", seg)
            seg = re.sub(r"^build/bin/", "", seg)
            m = re.match(r"^(rockex(?:-\w+)?)(\s.*)?$", seg)
            if not m:
                continue
            binary, rest = m.group(1), (m.group(2) or "").split()
            sub = []
            if binary == "rockex" and rest and not rest[0].startswith(("-", "[")):
                sub = [rest.pop(0)]
                while len(rest) >= 2 and rest[0] == "|":  # rockex collect | dataset | replay
                    rest.pop(0)
                    sub.append(rest.pop(0))
            found.append((binary, sub, rest, seg))
    return found


def flags(tokens):
    out = []
    for t in tokens:
        t = t.strip("[]")
        m = re.match(r"^(--[a-z][a-z0-9-]*)", t)
        if m:
            out.append(m.group(1))
    return out


def help_text(argv):
    rc, out, err = run(argv + ["--help"], timeout=20)
    return rc, out + err


def subcommands_of(help_output):
    """The subcommand names a CLI11 --help lists."""
    return re.findall(r"^  ([a-z][a-z0-9-]*)\s", help_output.split("Subcommands:", 1)[-1], re.M) \
        if "Subcommands:" in help_output else []


def check_lines_against_help(cmds):
    top_rc, top_help = help_text([os.path.join(BIN, "rockex")])
    if top_rc != 0:
        fail("rockex --help exits %s" % top_rc)
    listed = subcommands_of(top_help)
    helps = {}
    checked = 0
    for binary, subs, rest, seg in cmds:
        path = os.path.join(BIN, binary)
        if not os.path.exists(path):
            fail("README: `%s`: no binary %s" % (seg, path))
            continue
        # `mcap info|validate|recover ...`, `bench rpc`: a nested subcommand per alternative.
        nested = [[]]
        if rest and re.match(r"^[a-z][a-z|-]*$", rest[0]) and binary == "rockex" and len(subs) == 1:
            nested = [[n] for n in rest.pop(0).split("|")]
        for sub in subs or [None]:
            # `rockex WORD --help` prints the top-level help when WORD is no
            # subcommand, so check the names against the --help listings.
            if sub and sub not in listed:
                fail("README: `%s`: rockex has no subcommand %s" % (seg, sub))
                continue
            for more in nested:
                if more:
                    parent = help_text([path, sub])[1]
                    if "Subcommands:" not in parent:  # a positional with choices: `bench rpc`
                        if not re.search(r"\b%s\b" % re.escape(more[0]), parent):
                            fail("README: `%s`: rockex %s takes no %s" % (seg, sub, more[0]))
                        more = []
                    elif more[0] not in subcommands_of(parent):
                        fail("README: `%s`: rockex %s has no subcommand %s" % (seg, sub, more[0]))
                        continue
                argv = [path] + ([sub] if sub else []) + more
                key = tuple(argv)
                if key not in helps:
                    helps[key] = help_text(argv)
                rc, text = helps[key]
                if rc != 0:
                    fail("README: `%s`: `%s --help` exits %s: %s" % (seg, " ".join(argv[1:]) or binary, rc,
                                                                     text.strip()[:200]))
                    continue
                for f in flags(rest):
                    if not re.search(re.escape(f) + r"\b", text) and not (
                            binary == "rockex" and re.search(re.escape(f) + r"\b", top_help)):
                        fail("README: `%s`: %s does not take %s" % (seg, " ".join(argv[1:]) or binary, f))
                checked += 1
    # Every subcommand of `rockex --help` has a working --help; those the
    # README never names are listed (a note, not a failure).
    if not listed:
        fail("rockex --help lists no subcommands")
    named = {s for _, subs, _, _ in cmds for s in subs}
    for sub in listed:
        rc, text = help_text([os.path.join(BIN, "rockex"), sub])
        if rc != 0:
            fail("`rockex %s --help` exits %s: %s" % (sub, rc, text.strip()[:200]))
    missing = [s for s in listed if s not in named]
    if missing:
        print("note: subcommands the README does not name: " + " ".join(missing), flush=True)
    return checked


def write_inputs(d):
    rng = random.Random(17)
    u = lambda: rng.uniform(-1, 1)
    inputs = "x_rb,z_rb,theta_r,theta_b,lambda_r,phi,dL_b,dtheta_b"
    with open(os.path.join(d, "D.csv"), "w") as f:
        f.write(inputs + ",dx_rb,dz_rb,dtheta_r\n")
        for _ in range(30):
            xi = [0.1 * u(), 0.05 * u(), 0.3 * u(), 0.2 * u(), 0.1 + 0.05 * u(), 1.5 * u(), 0.01 + 0.01 * u(),
                  0.05 * u()]
            y = [0.5 * xi[6] * math.cos(xi[5]), 0.3 * xi[6] * math.sin(xi[5]), 0.2 * xi[7]]
            f.write(",".join("%.17g" % v for v in xi + y) + "\n")
    with open(os.path.join(d, "X.csv"), "w") as f:
        f.write(inputs + "\n")
        for _ in range(5):
            f.write(",".join("%.6g" % (0.1 * u()) for _ in range(8)) + "\n")


def tool_block(text):
    m = re.search(r"^## The command-line tool\n+```\n(.*?)^```", text, re.S | re.M)
    return m.group(1).splitlines() if m else []


def run_quick(text, d):
    rig = "readme%d" % os.getpid()
    fill = {"D.csv": "D.csv", "M.pb": "M.pb", "X.csv": "X.csv", "Y.csv": "Y.csv", "TOPIC": "ModelStatus", "R": rig}
    # Order matters: train makes the model the others read.
    order = ["train", "model-info", "predict", "topics", "echo"]
    by_sub = {}
    for binary, subs, rest, seg in commands(tool_block(text)):
        if binary == "rockex" and len(subs) == 1 and subs[0] in order:
            by_sub.setdefault(subs[0], seg)
    for sub in order:
        if sub not in by_sub:
            fail("README's command-line block has no `rockex %s` line" % sub)
            continue
        seg = by_sub[sub]
        words = shlex.split(seg)
        plain = [w for w in re.sub(r"\[[^\]]*\]", " ", seg).split()]
        variants = [plain]
        if sub == "model-info" and plain != words:
            variants.append([w.strip("[]") for w in words])  # with its options: --json
        for v in variants:
            argv = [os.path.join(BIN, "rockex")] + [fill.get(w, w) for w in v[1:]]
            if sub == "echo":
                argv += ["--timeout", "2"]
            rc, out, err = run(argv, cwd=d, timeout=120)
            shown = " ".join(argv[1:])
            print("ran: rockex %s -> %s" % (shown, rc), flush=True)
            if rc != 0:
                fail("`rockex %s` (README: `%s`) exits %s: %s" % (shown, seg, rc, (err or out).strip()[:300]))
            elif sub == "predict":
                with open(os.path.join(d, "Y.csv")) as f:
                    rows = [l for l in f.read().splitlines() if l.strip()]
                if len(rows) != 6:
                    fail("`rockex %s` wrote %d lines, expected a header and 5 rows" % (shown, len(rows)))
            elif sub == "model-info" and "--json" in argv:
                import json
                try:
                    json.loads(out)
                except ValueError:
                    fail("`rockex %s` does not print JSON: %s" % (shown, out[:200]))


def main():
    with open(README) as f:
        text = f.read()
    cmds = commands(code_blocks(text))
    if len(cmds) < 20:
        fail("only %d rockex command lines found in README.md" % len(cmds))
    n = check_lines_against_help(cmds)
    print("checked %d README command lines against --help" % n, flush=True)
    with tempfile.TemporaryDirectory(prefix="rockex-readme-") as d:
        write_inputs(d)
        run_quick(text, d)
    if failures:
        print("%d README command(s) do not match the code" % len(failures))
        return 1
    print("README commands OK")
    return 0


if __name__ == "__main__":
    sys.exit(main())
