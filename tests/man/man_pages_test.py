#!/usr/bin/env python3
"""The man pages (docs/man/TOOL.md -> build/man/man1/TOOL.1) against the tools themselves (issue 13).

Without --run-examples: every tool under tools/ has a page and a built man page; each renders
with groff -man -ww without a warning; for every tool and subcommand, the long options its
--help prints are exactly those its page's OPTIONS define (the tool's own, plus "options of
every command" for a subcommand), and its --help ends with the page's examples.

With --run-examples TOOL: runs that page's EXAMPLES as written (blocks marked `sh no-test` are
left out), in order, in a scratch folder holding links to the source tree's examples/ and
models/, with the built tools on PATH; every command must exit 0. Exit 77 (skipped) when a
tool an example needs was not built (-DSAM_WITH_TORCH=OFF).
"""
import argparse
import os
import re
import shutil
import subprocess
import sys
import time

failures = []


def fail(msg):
    failures.append(msg)
    print("FAIL: " + msg, file=sys.stderr)


def tool_binary(tools_dir, tool):
    p = os.path.join(tools_dir, tool, tool)
    return p if os.access(p, os.X_OK) else None


def run_help(binary, args):
    r = subprocess.run([binary] + args + ["--help"], capture_output=True, text=True, timeout=120)
    if r.returncode != 0:
        fail(f"{' '.join([os.path.basename(binary)] + args)} --help: exit {r.returncode}: {r.stderr.strip()}")
    return r.stdout


def help_long_options(text):
    opts = set()
    for line in text.split("\n"):
        # An option's names start its line, two spaces in (four in an option group); descriptions
        # that go on over lines are indented far deeper.
        m = re.match(r" {2,6}(-[^\s]+)", line)
        if m:
            for name in m.group(1).split(","):
                name = re.sub(r"\{.*\}$", "", name.lstrip("!"))  # --no-tune{false}
                if name.startswith("--"):
                    opts.add(name)
    return opts


def help_subcommands(text):
    subs, inside = [], False
    for line in text.split("\n"):
        if line.startswith("Subcommands:"):
            inside = True
        elif inside and re.match(r"  [a-z]", line):
            subs.append(line.split()[0])
        elif inside and not line.startswith(" "):
            inside = False
    return subs


def check_pages(args, md2man):
    tools = sorted(d for d in os.listdir(os.path.join(args.source, "tools"))
                   if os.path.isfile(os.path.join(args.source, "tools", d, "CMakeLists.txt")))
    for tool in tools:
        md = os.path.join(args.source, "docs", "man", tool + ".md")
        if not os.path.isfile(md):
            fail(f"{tool}: no man page source docs/man/{tool}.md")
            continue
        try:
            page = md2man.parse(md)
        except md2man.PageError as e:
            fail(str(e))
            continue
        roff = os.path.join(args.man, tool + ".1")
        if not os.path.isfile(roff):
            fail(f"{tool}: no built man page {roff} (is it in SAM_MAN_PAGES, docs/man/CMakeLists.txt?)")
        else:
            r = subprocess.run(["groff", "-man", "-Tutf8", "-ww", "-z", roff], capture_output=True, text=True)
            if r.returncode != 0 or r.stderr.strip():
                fail(f"{tool}.1 does not render cleanly: {r.stderr.strip()}")
        binary = tool_binary(args.tools, tool)
        if binary is None:
            print(f"{tool}: not built here; its --help is not compared", file=sys.stderr)
            continue
        man_opts = md2man.options(page)
        man_examples = md2man.examples(page)
        top = run_help(binary, [])
        commands = [(None, top)] + [(s, run_help(binary, [s])) for s in help_subcommands(top)]
        for sub in man_opts:
            if sub is not None and sub not in dict(commands):
                fail(f"{tool}: the page has options for '{sub}', which --help does not list as a subcommand")
        for sub, text in commands:
            name = tool + ("" if sub is None else " " + sub)
            footer = md2man.help_footer(man_examples.get(sub, []))
            if not footer:
                fail(f"{name}: no examples in its page's EXAMPLES")
            elif not text.rstrip().endswith(footer.rstrip()):
                fail(f"{name}: --help does not end with the page's examples (rebuild? add_footers called?)")
            body = text[: text.rfind("Examples:")] if footer and "Examples:" in text else text
            have = help_long_options(body)
            documented = man_opts.get(sub, set())
            allowed = documented | (man_opts.get(None, set()) if sub is not None else set())
            for o in sorted(have - allowed):
                fail(f"{name}: {o} is in --help but not in docs/man/{tool}.md, OPTIONS" +
                     ("" if sub is None else f", ### {sub}"))
            for o in sorted(documented - have):
                fail(f"{name}: {o} is in docs/man/{tool}.md but not in its --help")


def commands_of(lines):
    """Example lines -> shell commands (comments dropped, backslash continuations joined)."""
    out, cur = [], ""
    for line in lines:
        if not cur and (not line.strip() or line.lstrip().startswith("#")):
            continue
        if line.rstrip().endswith("\\"):
            cur += line.rstrip()[:-1] + " "
            continue
        out.append(cur + line)
        cur = ""
    if cur:
        out.append(cur)
    return out


def run_examples(args, md2man):
    tool = args.run_examples
    page = md2man.parse(os.path.join(args.source, "docs", "man", tool + ".md"))
    blocks = []
    for sub, bl in md2man.examples(page).items():
        blocks += [lines for info, lines in bl if "no-test" not in info.split()]
    commands = [c for lines in blocks for c in commands_of(lines)]
    tools = [d for d in os.listdir(os.path.join(args.source, "tools"))]
    missing = sorted({t for c in commands for t in re.findall(r"\b(sam-[a-z-]+)\b", c)
                      if t in tools and tool_binary(args.tools, t) is None})
    if missing:
        print(f"skipped: the examples need {', '.join(missing)}, not built here", file=sys.stderr)
        return 77
    scratch = args.scratch
    shutil.rmtree(scratch, ignore_errors=True)
    os.makedirs(scratch)
    for d in ("examples", "models"):
        os.symlink(os.path.join(args.source, d), os.path.join(scratch, d))
    env = dict(os.environ)
    env["PATH"] = os.pathsep.join([os.path.join(args.tools, t) for t in sorted(tools)] + [env.get("PATH", "")])
    env.pop("SOURCE_DATE_EPOCH", None)
    for c in commands:
        t0 = time.monotonic()
        r = subprocess.run(["bash", "-e", "-o", "pipefail", "-c", c], cwd=scratch, env=env, capture_output=True,
                           text=True, timeout=300)
        dt = time.monotonic() - t0
        print(f"{dt:6.1f} s  rc {r.returncode}  {c}", file=sys.stderr)
        if r.returncode != 0:
            fail(f"example exits {r.returncode}: {c}\n{r.stderr.strip()[-2000:]}")
    shutil.rmtree(scratch, ignore_errors=True)
    return 0


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--tools", required=True, help="build/tools")
    ap.add_argument("--source", required=True, help="the source tree")
    ap.add_argument("--man", required=True, help="build/man/man1")
    ap.add_argument("--run-examples", metavar="TOOL")
    ap.add_argument("--scratch", help="folder the examples run in (removed first)")
    args = ap.parse_args()
    for k in ("tools", "source", "man", "scratch"):
        if getattr(args, k):
            setattr(args, k, os.path.abspath(getattr(args, k)))
    sys.path.insert(0, os.path.join(args.source, "docs", "man"))
    sys.dont_write_bytecode = True  # no __pycache__ in the source tree
    import md2man
    if args.run_examples:
        if not args.scratch:
            ap.error("--run-examples needs --scratch")
        rc = run_examples(args, md2man)
        if rc == 77:
            return 77
    else:
        if shutil.which("groff") is None:
            fail("groff is not installed (groff-base, scripts/install-deps)")
        check_pages(args, md2man)
    if failures:
        print(f"{len(failures)} failure(s)", file=sys.stderr)
        return 1
    print("ok", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
