#!/usr/bin/env python3
"""Mutation check: each mutant of mutants.txt applied to a copy of the tree.

For every mutant (one literal pattern -> replacement in one source file) the
copy's file is changed, the test target that covers it is rebuilt, and the
target's binary is run with the mutant's GoogleTest filter. A failing run
kills the mutant; a passing run lets it survive. A mutant marked
`equivalent = <reason>` is expected to survive (the reason says why no test
can tell it from the original); it is not counted against the kill rate.

The copy lives in --work (default /tmp/mrsim-mutation) and is kept between
runs, so only the mutated file and the test binary are rebuilt per mutant
(ccache makes the rebuild of the restored original cheap). The real tree is
never modified.

Exit status: 0 when every non-equivalent mutant is killed, 1 otherwise, 2 on
a broken list (pattern missing or not unique), a failing baseline or a
mutant that does not compile.
"""
import argparse
import os
import subprocess
import sys
import time
from pathlib import Path

KEYS = ("file", "test", "from", "to", "equivalent")


def parse_list(path):
    """[name] sections with `key = value` lines; `#` starts a comment line.
    In from/to, \\n stands for a newline and \\\\ for a backslash."""
    mutants, cur = [], None
    for lineno, raw in enumerate(Path(path).read_text().splitlines(), 1):
        line = raw.strip()
        if not line or line.startswith("#"):
            continue
        if line.startswith("[") and line.endswith("]"):
            cur = {"name": line[1:-1], "line": lineno}
            mutants.append(cur)
            continue
        key, sep, value = line.partition(" = ")
        key = key.strip()
        if not sep or cur is None or key not in KEYS:
            sys.exit(f"{path}:{lineno}: expected `key = value` with key in {KEYS} inside a [section]")
        if key in ("from", "to"):
            value = value.replace("\\\\", "\0").replace("\\n", "\n").replace("\0", "\\")
        cur[key] = value
    names = set()
    for m in mutants:
        for k in ("file", "test", "from", "to"):
            if k not in m:
                sys.exit(f"{path}:{m['line']}: mutant {m['name']} lacks `{k}`")
        if m["name"] in names:
            sys.exit(f"{path}:{m['line']}: duplicate mutant name {m['name']}")
        names.add(m["name"])
        target, _, filt = m["test"].partition(" ")
        m["target"], m["filter"] = target, filt.strip() or "*"
    return mutants


def sync_tree(src, dst):
    """Makes dst a copy of src's files (without build*/, out/, .git). Files
    whose content is unchanged keep their mtime, so the kept build directory
    only rebuilds what changed; copied files get a new mtime."""
    def skip(rel):
        top = rel.parts[0]
        return top.startswith("build") or top in ("out", ".git") or ".git" in rel.parts
    wanted = set()
    for path in sorted(src.rglob("*")):
        rel = path.relative_to(src)
        if skip(rel) or path.is_dir():
            continue
        wanted.add(rel)
        target = dst / rel
        data = path.read_bytes()
        if target.is_file() and target.read_bytes() == data:
            continue
        target.parent.mkdir(parents=True, exist_ok=True)
        target.write_bytes(data)
        target.chmod(path.stat().st_mode & 0o777)
    for path in sorted(dst.rglob("*"), reverse=True):
        rel = path.relative_to(dst)
        if skip(rel):
            continue
        if path.is_file() and rel not in wanted:
            path.unlink()


def run(cmd, cwd=None, timeout=None, env=None):
    try:
        p = subprocess.run(cmd, cwd=cwd, env=env, timeout=timeout, stdout=subprocess.PIPE,
                           stderr=subprocess.STDOUT, text=True)
        return p.returncode, p.stdout
    except subprocess.TimeoutExpired as e:
        out = e.stdout.decode() if isinstance(e.stdout, bytes) else (e.stdout or "")
        return "timeout", out


def main():
    here = Path(__file__).resolve().parent
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--list", default=str(here / "mutants.txt"))
    ap.add_argument("--source", default=str(here.parent.parent), help="tree to copy (default: this repository)")
    ap.add_argument("--work", default=os.environ.get("MRSIM_MUTATION_DIR", "/tmp/mrsim-mutation"))
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--timeout", type=int, default=900, help="seconds per test run (a hang counts as killed)")
    ap.add_argument("--only", default="", help="comma-separated mutant names (default: all)")
    ap.add_argument("--first", type=int, default=0, help="run only the first N mutants (smoke)")
    ap.add_argument("--report", default="", help="also write the report here")
    ap.add_argument("--check", action="store_true",
                    help="only check the list: every pattern occurs exactly once in the source tree")
    args = ap.parse_args()

    mutants = parse_list(args.list)
    if args.only:
        wanted = set(args.only.split(","))
        unknown = wanted - {m["name"] for m in mutants}
        if unknown:
            sys.exit(f"unknown mutants: {', '.join(sorted(unknown))}")
        mutants = [m for m in mutants if m["name"] in wanted]
    if args.first:
        mutants = mutants[: args.first]

    src, work = Path(args.source).resolve(), Path(args.work).resolve()
    for m in mutants:
        f = src / m["file"]
        n = f.read_text().count(m["from"]) if f.is_file() else 0
        if n != 1:
            sys.exit(f"{args.list}:{m['line']}: mutant {m['name']}: pattern found {n} times in {m['file']} (need 1)")
    if args.check:
        print(f"{len(mutants)} mutants, every pattern found once")
        return 0
    tree, build = work / "tree", work / "tree" / "build"
    work.mkdir(parents=True, exist_ok=True)
    sync_tree(src, tree)
    env = dict(os.environ)
    env.setdefault("CCACHE_DIR", "/work/.ccache")
    env["CCACHE_BASEDIR"] = str(work)  # paths below it hash relative: hits from other trees' builds
    originals = {}
    for m in mutants:
        f = tree / m["file"]
        if m["file"] not in originals:
            if not f.is_file():
                sys.exit(f"mutant {m['name']}: no file {m['file']}")
            originals[m["file"]] = f.read_text()
            f.touch()  # an earlier run may have left a mutant's object behind
        n = originals[m["file"]].count(m["from"])
        if n != 1:
            sys.exit(f"{args.list}:{m['line']}: mutant {m['name']}: pattern found {n} times in {m['file']} (need 1)")
    if not (build / "CMakeCache.txt").exists():
        code, out = run(["cmake", "-S", str(tree), "-B", str(build), "-DCMAKE_BUILD_TYPE=Release",
                         "-DCMAKE_CXX_COMPILER_LAUNCHER=ccache", "-DMRSIM_BUILD_BENCH=OFF"], env=env)
        if code != 0:
            sys.exit(f"configure failed:\n{out}")

    def build_and_test(target, filt):
        code, out = run(["cmake", "--build", str(build), "--target", target, "-j", str(args.jobs)], env=env)
        if code != 0:
            return "build-failed", out
        code, out = run([str(build / "tests" / target), f"--gtest_filter={filt}", "--gtest_brief=1"],
                        cwd=build / "tests", timeout=args.timeout, env=env)
        return code, out

    # Baseline: every (target, filter) must pass unmutated.
    for target, filt in sorted({(m["target"], m["filter"]) for m in mutants}):
        t0 = time.time()
        code, out = build_and_test(target, filt)
        print(f"baseline {target} {filt}: {'ok' if code == 0 else code} ({time.time() - t0:.0f} s)", flush=True)
        if code != 0:
            print(out[-4000:])
            sys.exit(2)

    results = []
    for i, m in enumerate(mutants, 1):
        f = tree / m["file"]
        f.write_text(originals[m["file"]].replace(m["from"], m["to"], 1))
        t0 = time.time()
        try:
            code, out = build_and_test(m["target"], m["filter"])
        finally:
            f.write_text(originals[m["file"]])  # new mtime: the next build recompiles it
        if code == "build-failed":
            status = "STILLBORN"
        elif code == 0:
            status = "equivalent" if "equivalent" in m else "SURVIVED"
        else:
            status = "killed" + (" (timeout)" if code == "timeout" else "")
        failed = [l.split("] ", 1)[1].split(" (")[0] for l in out.splitlines() if l.startswith("[  FAILED  ]") and "] " in l]
        results.append((m, status, failed))
        print(f"[{i}/{len(mutants)}] {m['name']}: {status} ({time.time() - t0:.0f} s)"
              + (f" by {failed[0]}" if failed else ""), flush=True)
        if status == "STILLBORN":
            print(out[-3000:])

    # Rebuild the restored tree so a later run starts from the original objects.
    for target in sorted({m["target"] for m in mutants}):
        run(["cmake", "--build", str(build), "--target", target, "-j", str(args.jobs)], env=env)

    live = [r for r in results if "equivalent" not in r[0]]
    killed = sum(1 for r in live if r[1].startswith("killed"))
    lines = [f"mutants: {len(results)} ({len(results) - len(live)} documented equivalent)",
             f"killed: {killed} of {len(live)} non-equivalent"
             + (f" ({100.0 * killed / len(live):.1f} %)" if live else "")]
    for m, status, _ in results:
        if status in ("SURVIVED", "STILLBORN"):
            lines.append(f"  {status}: {m['name']} ({m['file']})")
        elif "equivalent" in m:
            lines.append(f"  {status}: {m['name']} -- {m['equivalent']}")
    report = "\n".join(lines)
    print(report)
    if args.report:
        Path(args.report).write_text(report + "\n")
    if any(r[1] == "STILLBORN" for r in results):
        return 2
    return 0 if killed == len(live) else 1


if __name__ == "__main__":
    sys.exit(main())
