#!/usr/bin/env python3
"""Checks that the documentation does what it says (docs/testing.md, "The documentation").

  check_docs.py examples --repo SRC --build BIN [--timeout S] [--python PY] FILE.md...
      Runs every shell block marked as an example, each in its own temporary
      directory, and fails naming FILE:LINE of each block that fails or runs
      longer than the time limit.
  check_docs.py links --repo SRC FILE.md...
      Every relative link and image resolves to a file or folder inside the
      repository (and every #anchor to a heading of the file it names); no link
      leaves the repository, and the text names no document outside it. Every
      docs/NAME.md the code and the build files name exists.
  check_docs.py help --repo SRC --mrsim BIN/mrsim
      Every command has its own --help (exit 0, "usage: mrsim COMMAND"), and
      every option a command's source file compares its arguments with appears
      in that command's help.
  check_docs.py selftest
      The three checks above on made-up inputs: each must catch what it is for.

An example block is a fenced block whose info string is `sh example` (or
`bash example`): GitHub highlights it as sh and ignores the second word. The
block runs as one bash script with `set -euo pipefail` in a temporary directory
that holds a symbolic link to every top-level entry of the repository (so
`worlds/`, `experiments/problems/` ... resolve as from the repository root) and
`build` -> the build directory, so the commands read exactly as typed from the
repository root, and whatever they write (`out/...`) lands in the temporary
directory. A block may add `needs=python` (skipped when the build has no Python
module), `needs=mpi` (skipped when the build has no MPI; run as root, with OpenMPI's two
ALLOW variables set) or `timeout=S` (its own limit in seconds) after `example`. With
--python, the blocks' `python3` is that interpreter (the one the module is built
for, which need not be the first python3 on PATH).
"""
import argparse
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time

FENCE = re.compile(r"^(\s*)(`{3,}|~{3,})\s*([^`]*)$")


def script_header(rel, line):
    """Three lines before the block's body: body line k is script line 3 + k, Markdown line `line` + k."""
    return ["set -euo pipefail",
            f"trap 'echo \"check_docs: {rel}:$((LINENO + {line - 3})): failed: $BASH_COMMAND\" >&2' ERR",
            ""]


def read_lines(path):
    with open(path, encoding="utf-8") as f:
        return f.read().split("\n")


def fenced_blocks(lines):
    """Yields (line of the opening fence, 1-based; info string; body lines)."""
    i = 0
    while i < len(lines):
        m = FENCE.match(lines[i])
        if not m:
            i += 1
            continue
        indent, fence, info = m.group(1), m.group(2), m.group(3).strip()
        start = i
        body = []
        i += 1
        while i < len(lines):
            close = lines[i].strip()
            if close.startswith(fence[0] * len(fence)) and set(close) <= {fence[0]}:
                break
            line = lines[i]
            body.append(line[len(indent):] if line.startswith(indent) else line.lstrip())
            i += 1
        yield start + 1, info, body
        i += 1


def example_blocks(path):
    """The example blocks of a Markdown file: (line, options dict, body)."""
    out = []
    for line, info, body in fenced_blocks(read_lines(path)):
        words = info.split()
        if len(words) < 2 or words[0] not in ("sh", "bash") or words[1] != "example":
            continue
        opts = {}
        for w in words[2:]:
            key, _, value = w.partition("=")
            opts[key] = value
        out.append((line, opts, body))
    return out


def link_repo(repo, build, into):
    """Links every top-level entry of `repo` (but .git, out, build*) and build -> `build`."""
    for name in os.listdir(repo):
        if name in (".git", "out") or name.startswith("build"):
            continue
        os.symlink(os.path.join(repo, name), os.path.join(into, name))
    os.symlink(os.path.abspath(build), os.path.join(into, "build"))


def build_has_mpi(build):
    """Whether the build was configured with the MPI episode farm (MRSIM_MPI in its CMake cache)."""
    try:
        with open(os.path.join(build, "CMakeCache.txt"), encoding="utf-8") as f:
            return re.search(r"^MRSIM_MPI:BOOL=(ON|TRUE|1)$", f.read(), re.MULTILINE) is not None
    except OSError:
        return False


def run_block(repo, build, rel, line, opts, body, timeout, python=None):
    """Runs one block; returns None on success, else a message naming rel:line.
    `python`: the interpreter the blocks' `python3` is (the one the module was built for)."""
    where = f"{rel}:{line}"
    if "needs" in opts and opts["needs"] == "python":
        if not os.path.exists(os.path.join(build, "python", "mrsim", "__init__.py")):
            print(f"{where}: skipped (the build has no Python module)")
            return None
    if "needs" in opts and opts["needs"] == "mpi" and not build_has_mpi(build):
        print(f"{where}: skipped (the build has no MPI)")
        return None
    limit = float(opts.get("timeout", timeout))
    work = tempfile.mkdtemp(prefix="mrsim-doc-example-")
    try:
        link_repo(repo, build, work)
        env = dict(os.environ)
        if opts.get("needs") == "mpi" and os.geteuid() == 0:
            # OpenMPI's mpirun refuses root without these two (the page says so).
            env.update(OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
        if python:
            os.makedirs(os.path.join(work, ".bin"))
            os.symlink(os.path.abspath(python), os.path.join(work, ".bin", "python3"))
            env["PATH"] = os.path.join(work, ".bin") + os.pathsep + env.get("PATH", "")
        script = "\n".join(script_header(rel, line) + body) + "\n"
        t0 = time.monotonic()
        proc = subprocess.Popen(["bash", "-c", script], cwd=work, env=env, stdout=subprocess.PIPE,
                                stderr=subprocess.STDOUT, start_new_session=True)
        try:
            output, _ = proc.communicate(timeout=limit)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            output, _ = proc.communicate()
            return f"{where}: example ran longer than its limit of {limit:g} s\n" + tail(output)
        took = time.monotonic() - t0
        if proc.returncode != 0:
            return f"{where}: example failed (exit {proc.returncode})\n" + tail(output)
        print(f"{where}: ok ({took:.1f} s)")
        return None
    finally:
        shutil.rmtree(work, ignore_errors=True)


def tail(output, n=25):
    text = output.decode("utf-8", "replace").rstrip("\n").split("\n")
    return "\n".join("    " + t for t in text[-n:])


def cmd_examples(args):
    failures = []
    count = 0
    for path in args.files:
        rel = os.path.relpath(path, args.repo)
        for line, opts, body in example_blocks(path):
            count += 1
            msg = run_block(args.repo, args.build, rel, line, opts, body, args.timeout, args.python)
            if msg:
                print(msg)
                failures.append(msg.split("\n")[0])
    print(f"check_docs examples: {count} blocks, {len(failures)} failed")
    for f in failures:
        print("  " + f)
    return 1 if failures else 0


# --- links -------------------------------------------------------------------

LINK = re.compile(r"!?\[((?:[^\[\]]|\[[^\]]*\])*)\]\(\s*<?([^)\s>]*)>?(?:\s+\"[^\"]*\")?\s*\)")
REF_DEF = re.compile(r"^\s{0,3}\[[^\]]+\]:\s*<?(\S+?)>?(?:\s+\"[^\"]*\")?\s*$")
CODE_SPAN = re.compile(r"(`+)(.+?)\1")
SCHEME = re.compile(r"^[A-Za-z][A-Za-z0-9+.-]*:")
# Documents that are not part of the repository must not be named.
FORBIDDEN = [
    (re.compile(r"\.\./shared"), "a path outside the repository"),
    (re.compile(r"\b(SPEC|PITFALLS|DESIGN)(\.md)?\b"), "a document outside the repository"),
    (re.compile(r"\bissues?\b(\s*#?\d+|'s)?", re.IGNORECASE), "an issue instead of the repository's own words"),
]


def prose_lines(lines):
    """(line number, text) of the lines outside fenced blocks."""
    inside = None
    for n, text in enumerate(lines, 1):
        m = FENCE.match(text)
        if inside is None and m:
            inside = m.group(2)[0] * len(m.group(2))
            continue
        if inside is not None:
            s = text.strip()
            if s.startswith(inside) and set(s) <= {inside[0]}:
                inside = None
            continue
        yield n, text


def slugs(path, cache={}):
    """GitHub's anchors of the headings of a Markdown file."""
    if path in cache:
        return cache[path]
    seen = {}
    out = set()
    for _, text in prose_lines(read_lines(path)):
        m = re.match(r"^\s{0,3}#{1,6}\s+(.*?)\s*#*\s*$", text)
        if not m:
            continue
        title = LINK.sub(lambda l: l.group(1), m.group(1))
        slug = re.sub(r"[^\w\- ]", "", title.lower()).replace(" ", "-")
        k = seen.get(slug, 0)
        seen[slug] = k + 1
        out.add(slug if k == 0 else f"{slug}-{k}")
    cache[path] = out
    return out


def check_target(repo, path, target):
    """None if `target` (a link in `path`) resolves inside the repository, else why not."""
    if not target:
        return "an empty link"
    if SCHEME.match(target) or target.startswith("//"):
        return f"{target} points outside the repository"
    file_part, _, anchor = target.partition("#")
    dest = path if not file_part else os.path.normpath(os.path.join(os.path.dirname(path), file_part))
    real_repo = os.path.realpath(repo)
    real = os.path.realpath(dest)
    if os.path.commonpath([real_repo, real]) != real_repo:
        return f"{target} points outside the repository"
    if not os.path.exists(dest):
        return f"{target}: no such file in the repository"
    if anchor and dest.endswith(".md") and anchor not in slugs(dest):
        return f"{target}: {os.path.relpath(dest, repo)} has no heading with the anchor #{anchor}"
    return None


def link_problems(repo, path):
    rel = os.path.relpath(path, repo)
    lines = read_lines(path)
    for n, text in enumerate(lines, 1):
        for rx, what in FORBIDDEN:
            m = rx.search(text)
            if m:
                yield f"{rel}:{n}: \"{m.group(0)}\" names {what}"
    for n, text in prose_lines(lines):
        plain = CODE_SPAN.sub("", text)
        targets = [m.group(2) for m in LINK.finditer(plain)]
        m = REF_DEF.match(plain)
        if m:
            targets.append(m.group(1))
        for t in targets:
            why = check_target(repo, path, t)
            if why:
                yield f"{rel}:{n}: {why}"


DOC_REF = re.compile(r"(?<![\w/.-])docs/[\w-]+\.(?:md|png)\b")
SOURCE_DIRS = ("planners", "planners_ompl", "sim", "render", "experiments", "python", "tests", "tools",
               "examples", "cmake")
SOURCE_SUFFIXES = (".cc", ".h", ".py", ".txt", ".cmake", ".sh")


def source_reference_problems(repo):
    """Every docs/NAME.md (or .png) the code names exists: after a page moves, no comment or help
    text points at its old place."""
    files = [os.path.join(repo, f) for f in ("Makefile", "CMakeLists.txt")]
    for d in SOURCE_DIRS:
        for root, dirs, names in os.walk(os.path.join(repo, d)):
            dirs[:] = [x for x in dirs if not x.startswith(".")]
            files += [os.path.join(root, n) for n in names if n.endswith(SOURCE_SUFFIXES)]
    me = os.path.realpath(__file__)
    for f in sorted(files):
        if not os.path.isfile(f) or os.path.realpath(f) == me:
            continue
        with open(f, encoding="utf-8", errors="replace") as fh:
            for n, text in enumerate(fh, 1):
                for ref in DOC_REF.findall(text):
                    if not os.path.exists(os.path.join(repo, ref)):
                        yield f"{os.path.relpath(f, repo)}:{n}: names {ref}, which does not exist"


def cmd_links(args):
    problems = [p for path in args.files for p in link_problems(args.repo, path)]
    problems += list(source_reference_problems(args.repo))
    for p in problems:
        print(p)
    print(f"check_docs links: {len(args.files)} files, {len(problems)} problems")
    return 1 if problems else 0


# --- help --------------------------------------------------------------------

# The command each source file parses the arguments of ("" : a dispatcher only).
COMMAND_OF_FILE = {
    "main.cc": "",
    "cli_exp.cc": "",
    "cli_run.cc": "run",
    "cli_plan.cc": "plan",
    "cli_cbba.cc": "cbba",
    "cli_world.cc": "world generate",
    "cli_render.cc": "world render",
    "cli_exp_visibility.cc": "exp visibility",
    "cli_exp_epo.cc": "exp epo",
    "cli_exp_surveillance.cc": "exp surveillance",
    "cli_exp_vmcpso_table.cc": "exp vmcpso-table",
    "cli_exp_moving_target.cc": "exp moving-target",
    "cli_exp_engagement.cc": "exp engagement-baselines",
    "cli_exp_marl.cc": "exp marl",
    "cli_exp_planner_arena.cc": "exp planner-arena",
    "cli_exp_planner_reliability.cc": "exp planner-reliability",
}
FLAG = re.compile(r"==\s*\"(--?[A-Za-z][\w-]*)\"")
# Dispatch: `cmd == "run"` (main.cc), `name == "epo"` (cli_exp.cc), `sub == "check"` (cli_world.cc).
DISPATCH = {"main.cc": ("cmd", ""), "cli_exp.cc": ("name", "exp"), "cli_world.cc": ("sub", "world")}


def source_text(sources, name):
    with open(os.path.join(sources, name), encoding="utf-8") as f:
        # Comments may name flags of other commands.
        return re.sub(r"//[^\n]*", "", f.read())


def help_of(mrsim, command):
    proc = subprocess.run([mrsim] + command.split() + ["--help"], stdout=subprocess.PIPE,
                          stderr=subprocess.PIPE, timeout=60)
    return proc.returncode, proc.stdout.decode("utf-8", "replace")


def help_problems(mrsim, sources):
    problems = []
    files = sorted(f for f in os.listdir(sources) if re.match(r"(cli_.*|main)\.cc$", f))
    for f in files:
        if f not in COMMAND_OF_FILE:
            problems.append(f"{sources}/{f}: not in check_docs.py's COMMAND_OF_FILE: which command's options does it parse?")
    commands = set()
    for f, (var, prefix) in DISPATCH.items():
        for name in re.findall(var + r"\s*==\s*\"([a-z][\w-]*)\"", source_text(sources, f)):
            if name in ("help",):
                continue
            commands.add((prefix + " " + name).strip())
            # Listed by its own dispatcher's help and by the top-level help.
            for where in sorted({prefix, ""}):
                _, text = help_of(mrsim, where)
                if not re.search(r"(^|\s)" + re.escape(name) + r"(?![\w-])", text):
                    problems.append(f"mrsim {where + ' ' if where else ''}--help does not list \"{name}\"")
    commands |= {c for c in COMMAND_OF_FILE.values() if c}
    for c in sorted(commands):
        code, text = help_of(mrsim, c)
        if code != 0:
            problems.append(f"mrsim {c} --help exits {code}")
        elif not text.startswith("usage: mrsim " + c):
            problems.append(f"mrsim {c} --help is not its own: it starts \"{text[:40]}\"")
    for f in files:
        c = COMMAND_OF_FILE.get(f)
        if not c:
            continue
        _, text = help_of(mrsim, c)
        for flag in sorted(set(FLAG.findall(source_text(sources, f))) - {"--help", "-h"}):
            if not re.search(r"(?<![\w-])" + re.escape(flag) + r"(?![\w-])", text):
                problems.append(f"{sources}/{f} parses {flag}, which mrsim {c} --help does not show")
    return problems


def cmd_help(args):
    problems = help_problems(args.mrsim, os.path.join(args.repo, "experiments"))
    for p in problems:
        print(p)
    print(f"check_docs help: {len(problems)} problems")
    return 1 if problems else 0


# --- selftest ----------------------------------------------------------------

def cmd_selftest(_args):
    """Each check on inputs made for it: what must pass passes, what must fail fails."""
    failures = []

    def expect(cond, what):
        if not cond:
            failures.append(what)

    with tempfile.TemporaryDirectory(prefix="mrsim-check-docs-") as repo:
        build = os.path.join(repo, "build")
        os.makedirs(os.path.join(build))
        os.makedirs(os.path.join(repo, "docs"))
        with open(os.path.join(repo, "data.txt"), "w") as f:
            f.write("42\n")
        doc = os.path.join(repo, "docs", "page.md")
        with open(doc, "w") as f:
            f.write("# A page\n\n## Second part\n\n"
                    "```sh example\ncat data.txt | grep -q 42\nmkdir -p out && echo hi > out/x\n```\n\n"
                    "```sh\nfalse  # not marked: never run\n```\n\n"
                    "```sh example\ntrue\nfalse\ntrue\n```\n\n"
                    "```sh example timeout=1\nsleep 30\n```\n\n"
                    "```sh example needs=python\nfalse\n```\n\n"
                    "[ok](../data.txt) [ok](#second-part) [ok](page.md#a-page) `[not a link](nowhere)`\n"
                    "[bad](missing.md) [bad](page.md#no-such) [bad](https://example.org) [bad](../../outside)\n")
        blocks = example_blocks(doc)
        expect([b[0] for b in blocks] == [5, 14, 20, 24], f"example blocks found at {[b[0] for b in blocks]}")
        results, took = [], []
        for b in blocks:
            t0 = time.monotonic()
            results.append(run_block(repo, build, "docs/page.md", *b, timeout=30))
            took.append(time.monotonic() - t0)
        expect(took[2] < 20, f"a block over its 1 s limit was not killed: it took {took[2]:.0f} s")
        expect(results[0] is None, f"a passing block failed: {results[0]}")
        expect(results[1] is not None and results[1].startswith("docs/page.md:14: example failed (exit 1)")
               and "check_docs: docs/page.md:16: failed: false" in results[1], f"a failing block gave {results[1]!r}")
        expect(results[2] is not None and "docs/page.md:20: example ran longer than its limit of 1 s" in results[2],
               f"a block over its time limit gave {results[2]!r}")
        expect(results[3] is None, "a needs=python block ran without a Python module")
        expect(run_block(repo, build, "docs/page.md", 1, {"needs": "mpi"}, ["false"], timeout=30) is None,
               "a needs=mpi block ran in a build without MPI")
        with open(os.path.join(build, "CMakeCache.txt"), "w") as f:
            f.write("MRSIM_MPI:BOOL=ON\n")
        expect(run_block(repo, build, "docs/page.md", 1, {"needs": "mpi"}, ["false"], timeout=30) is not None,
               "a needs=mpi block was skipped in a build with MPI")
        os.remove(os.path.join(build, "CMakeCache.txt"))
        expect(not os.path.exists(os.path.join(repo, "out")), "an example wrote into the repository")
        problems = list(link_problems(repo, doc))
        expect(len(problems) == 4 and all(p.startswith("docs/page.md:29: ") for p in problems),
               f"link problems: {problems}")
        with open(doc, "a") as f:
            f.write("see ../shared/notes, SPEC.md and issue 7\n")
        problems = list(link_problems(repo, doc))
        expect(sum(p.startswith("docs/page.md:30: ") for p in problems) == 3, f"forbidden names: {problems}")
        os.makedirs(os.path.join(repo, "sim"))
        with open(os.path.join(repo, "sim", "x.h"), "w") as f:
            f.write("// the format: docs/page.md\n// the old page: docs/gone.md\n")
        refs = list(source_reference_problems(repo))
        expect(refs == ["sim/x.h:2: names docs/gone.md, which does not exist"], f"source references: {refs}")

    with tempfile.TemporaryDirectory(prefix="mrsim-check-help-") as d:
        src = os.path.join(d, "experiments")
        os.makedirs(src)
        with open(os.path.join(src, "main.cc"), "w") as f:
            f.write('if (cmd == "plan") return 0;\nif (cmd == "cbba") return 0;  // a == "--not-a-flag"\n')
        with open(os.path.join(src, "cli_exp.cc"), "w") as f:
            f.write("")
        with open(os.path.join(src, "cli_world.cc"), "w") as f:
            f.write("")
        with open(os.path.join(src, "cli_plan.cc"), "w") as f:
            f.write('if (a == "--seed") ...; else if (a == "--hidden") ...; else if (a == "--help") ...;\n')
        with open(os.path.join(src, "cli_new.cc"), "w") as f:
            f.write("")
        fake = os.path.join(d, "mrsim")
        with open(fake, "w") as f:
            f.write('#!/bin/sh\ncase "$1" in\n  plan) echo "usage: mrsim plan FILE [--seed N]";;\n'
                    '  cbba) echo "usage: mrsim cbba FILE"; exit 0;;\n  exp) echo "usage: mrsim exp";;\n'
                    '  world) echo "usage: mrsim world";;\n  *) printf "usage: mrsim COMMAND\\n  plan FILE\\n";;\nesac\n')
        os.chmod(fake, 0o755)
        saved = dict(COMMAND_OF_FILE)
        COMMAND_OF_FILE.clear()
        COMMAND_OF_FILE.update({"main.cc": "", "cli_exp.cc": "", "cli_world.cc": "", "cli_plan.cc": "plan"})
        try:
            problems = help_problems(fake, src)
        finally:
            COMMAND_OF_FILE.clear()
            COMMAND_OF_FILE.update(saved)
        want = {f"{src}/cli_new.cc: not in check_docs.py's COMMAND_OF_FILE: which command's options does it parse?",
                "mrsim --help does not list \"cbba\"",
                f"{src}/cli_plan.cc parses --hidden, which mrsim plan --help does not show"}
        expect(set(problems) == want, f"help problems: {problems}")

    for f in failures:
        print("selftest: " + f)
    print(f"check_docs selftest: {len(failures)} failures")
    return 1 if failures else 0


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    sub = p.add_subparsers(dest="cmd", required=True)
    e = sub.add_parser("examples")
    e.add_argument("--repo", required=True)
    e.add_argument("--build", required=True)
    e.add_argument("--timeout", type=float, default=120)
    e.add_argument("--python", help="the python3 of the blocks (default: the one on PATH)")
    e.add_argument("files", nargs="+")
    l = sub.add_parser("links")
    l.add_argument("--repo", required=True)
    l.add_argument("files", nargs="+")
    h = sub.add_parser("help")
    h.add_argument("--repo", required=True)
    h.add_argument("--mrsim", required=True)
    sub.add_parser("selftest")
    args = p.parse_args()
    if hasattr(args, "repo"):
        args.repo = os.path.abspath(args.repo)
    if hasattr(args, "files"):
        args.files = [os.path.abspath(f) for f in args.files]
    return {"examples": cmd_examples, "links": cmd_links, "help": cmd_help, "selftest": cmd_selftest}[args.cmd](args)


if __name__ == "__main__":
    sys.exit(main())
