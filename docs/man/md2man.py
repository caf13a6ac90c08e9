#!/usr/bin/env python3
"""The man pages of the sam tools from their Markdown pages (docs/man/TOOL.md), python3 stdlib only.

One Markdown page per tool is the single source of its documentation: this script turns it into
the roff man page (build/man/man1/TOOL.1) and the examples into the footers of the tools' --help
(a generated C++ header), and tests/man/man_pages_test.py reads the same pages through the
functions below, so the man page, --help and docs cannot drift apart.

  md2man.py man --version 0.1.0 docs/man/sam-read.md build/man/man1/sam-read.1
  md2man.py examples build/generated/sam/cli/tool_examples.hpp docs/man/*.md

The Markdown subset (anything else is an error, so a page never renders half-right):
  # TOOL(1)                    first line: the page's name and section
  ## SECTION                   NAME, SYNOPSIS, DESCRIPTION, OPTIONS, ... (upper case)
  ### subcommand               a subcommand's part of OPTIONS or EXAMPLES (or any subsection)
  paragraphs                   with `code`, **bold**, *italic* and [text](link) (shown as text)
  - `--opt ARG`, `-o`: text    a definition (OPTIONS, EXIT STATUS, ENVIRONMENT: .TP); continuation
                               lines indented by two spaces
  - text                       a bullet
  ```sh ... ```                a code block; in EXAMPLES each is a list of examples: `# comment`
                               lines say what the next command does; ```sh no-test marks blocks
                               the example test must not run (slow, needs a browser or data)
"""
import os
import re
import sys

SECTIONS = ["NAME", "SYNOPSIS", "DESCRIPTION", "COMMANDS", "OPTIONS", "EXIT STATUS", "ENVIRONMENT", "FILES",
            "EXAMPLES", "SEE ALSO"]
REQUIRED = ["NAME", "SYNOPSIS", "DESCRIPTION", "OPTIONS", "EXIT STATUS", "ENVIRONMENT", "EXAMPLES", "SEE ALSO"]


class PageError(Exception):
    pass


def parse(path):
    """The page as {'name', 'section', 'sections': [(title, [(subtitle or None, [blocks])])]}.

    Blocks: ('para', text), ('def', term, text), ('bullet', text), ('code', info, [lines])."""
    with open(path, encoding="utf-8") as f:
        lines = f.read().split("\n")
    m = re.fullmatch(r"# ([a-z0-9-]+)\((\d)\)", lines[0]) if lines else None
    if not m:
        raise PageError(f"{path}:1: the first line must be '# TOOL(1)'")
    page = {"name": m.group(1), "section": m.group(2), "sections": [], "path": path}
    current = None  # list of blocks being filled
    para = []
    i = 1

    def flush():
        if para:
            if current is None:
                raise PageError(f"{path}:{i}: text before the first section")
            current.append(("para", " ".join(s.strip() for s in para)))
            para.clear()

    while i < len(lines):
        line = lines[i]
        lineno = i + 1
        if line.startswith("## "):
            flush()
            title = line[3:].strip()
            if title not in SECTIONS:
                raise PageError(f"{path}:{lineno}: unknown section '{title}' (known: {', '.join(SECTIONS)})")
            current = []
            page["sections"].append((title, [(None, current)]))
        elif line.startswith("### "):
            flush()
            if not page["sections"]:
                raise PageError(f"{path}:{lineno}: subsection before the first section")
            current = []
            page["sections"][-1][1].append((line[4:].strip(), current))
        elif line.startswith("```"):
            flush()
            info = line[3:].strip()
            body = []
            i += 1
            while i < len(lines) and not lines[i].startswith("```"):
                body.append(lines[i])
                i += 1
            if i == len(lines):
                raise PageError(f"{path}:{lineno}: code block not closed")
            if current is None:
                raise PageError(f"{path}:{lineno}: code before the first section")
            current.append(("code", info, body))
        elif line.startswith("- "):
            flush()
            text = [line[2:]]
            while i + 1 < len(lines) and lines[i + 1].startswith("  ") and lines[i + 1].strip():
                i += 1
                text.append(lines[i].strip())
            text = " ".join(t.strip() for t in text)
            d = re.match(r"((?:`[^`]+`)(?:, `[^`]+`)*): (.*)", text)
            if current is None:
                raise PageError(f"{path}:{lineno}: list before the first section")
            current.append(("def", d.group(1), d.group(2)) if d else ("bullet", text))
        elif line.startswith("|") or line.startswith("#"):
            raise PageError(f"{path}:{lineno}: tables and other headings are not in the man page subset")
        elif not line.strip():
            flush()
        else:
            para.append(line)
        i += 1
    flush()
    titles = [t for t, _ in page["sections"]]
    for t in REQUIRED:
        if t not in titles:
            raise PageError(f"{path}: no '## {t}' section")
    return page


def section(page, title):
    for t, subs in page["sections"]:
        if t == title:
            return subs
    return []


def long_options(term):
    """The long options a definition term names: `--image MAP`, `--no-tune` -> {'--image', '--no-tune'}."""
    return set(re.findall(r"(?<![\w-])--[a-z0-9][a-z0-9-]*", term))


def options(page):
    """{None: long options of the tool itself, 'sub': the subcommand's} from OPTIONS."""
    out = {}
    for sub, blocks in section(page, "OPTIONS"):
        opts = out.setdefault(sub, set())
        for b in blocks:
            if b[0] == "def":
                opts |= long_options(b[1])
    return out


def examples(page):
    """{None: the tool's own examples, 'sub': the subcommand's}: lists of (info, [lines])."""
    out = {}
    for sub, blocks in section(page, "EXAMPLES"):
        out[sub] = [(b[1], b[2]) for b in blocks if b[0] == "code"]
    return out


def help_footer(blocks):
    """The --help footer for a list of example blocks ('' when none)."""
    lines = [line for _, body in blocks for line in body]
    if not lines:
        return ""
    return "Examples:\n" + "\n".join(("  " + line).rstrip() for line in lines)


# ---- roff ----

def esc(text):
    return text.replace("\\", "\\e")


def esc_code(text):
    return esc(text).replace("-", "\\-")


def inline(text):
    out = []
    pos = 0
    for m in re.finditer(r"`([^`]+)`|\*\*([^*]+)\*\*|\*([^*]+)\*|\[([^\]]+)\]\(([^)]+)\)", text):
        out.append(esc(text[pos:m.start()]))
        if m.group(1) is not None:
            out.append("\\fB" + esc_code(m.group(1)) + "\\fR")
        elif m.group(2) is not None:
            out.append("\\fB" + esc(m.group(2)) + "\\fR")
        elif m.group(3) is not None:
            out.append("\\fI" + esc(m.group(3)) + "\\fR")
        else:
            out.append(inline(m.group(4)))
        pos = m.end()
    out.append(esc(text[pos:]))
    return "".join(out)


def term(text):
    """`--image MAP`, `-o FILE` -> bold option, italic argument."""
    parts = []
    for code in re.findall(r"`([^`]+)`", text):
        head, _, arg = code.partition(" ")
        s = "\\fB" + esc_code(head) + "\\fR"
        if arg:
            s += " \\fI" + esc_code(arg) + "\\fR"
        parts.append(s)
    return ", ".join(parts)


def line_safe(s):
    return "\\&" + s if s.startswith(".") or s.startswith("'") else s


def roff(page, version):
    name = page["name"]
    date = ""
    if os.environ.get("SOURCE_DATE_EPOCH", "").isdigit():
        import time
        date = time.strftime("%Y-%m-%d", time.gmtime(int(os.environ["SOURCE_DATE_EPOCH"])))
    out = [f'.\\" Generated by docs/man/md2man.py from docs/man/{name}.md: edit that, not this.',
           f'.TH "{name.upper()}" "{page["section"]}" "{date}" "sam {version}" "sam manual"', ".nh", ".ad l"]
    for title, subs in page["sections"]:
        out.append(f'.SH "{title}"')
        for sub, blocks in subs:
            if sub is not None:
                out.append(f'.SS "{esc(sub)}"')
            for b in blocks:
                if b[0] == "para":
                    if title == "NAME":
                        out.append(line_safe(inline(b[1]).replace(" - ", " \\- ", 1)))
                    else:
                        out += [".PP", line_safe(inline(b[1]))]
                elif b[0] == "def":
                    out += [".TP", line_safe(term(b[1])), line_safe(inline(b[2]))]
                elif b[0] == "bullet":
                    out += [".IP \\(bu 2", line_safe(inline(b[1]))]
                else:
                    out += [".PP", ".RS 4", ".nf"] + [line_safe(esc_code(l)) for l in b[2]] + [".fi", ".RE"]
    return "\n".join(out) + "\n"


def cxx_string(s):
    return '"' + s.replace("\\", "\\\\").replace('"', '\\"').replace("\n", '\\n"\n        "') + '"'


def header(pages):
    out = ["// Generated by docs/man/md2man.py from the EXAMPLES of docs/man/*.md: edit those, not this.",
           "// The same examples end each tool's --help and its man page (issue 13).",
           "#pragma once", "", "#include <string>", "", "#include <CLI/CLI.hpp>", "",
           "namespace sam::cli::examples {", "",
           '// The --help footer of a command ("sam-read", "sam-annotate import"); empty when it has none.',
           "inline std::string footer(const std::string& command) {"]
    for page in pages:
        for sub, blocks in sorted(examples(page).items(), key=lambda kv: kv[0] or ""):
            text = help_footer(blocks)
            if text:
                command = page["name"] + ("" if sub is None else " " + sub)
                out.append(f'    if (command == "{command}")\n        return {cxx_string(text)};')
    out += ["    return {};", "}", "",
            "// Sets the footers of app and of each of its subcommands to their examples.",
            "inline void add_footers(CLI::App& app) {",
            "    const std::string tool = app.get_name();",
            "    app.footer(footer(tool));",
            "    for (CLI::App* sub : app.get_subcommands([](CLI::App* s) { return !s->get_name().empty(); }))  // not option groups",
            '        sub->footer(footer(tool + " " + sub->get_name()));',
            "}", "", "}  // namespace sam::cli::examples", ""]
    return "\n".join(out)


def write(path, text, only_if_changed=False):
    """Atomically; with only_if_changed an unchanged file keeps its time (nothing recompiles)."""
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    if only_if_changed:
        try:
            with open(path, encoding="utf-8") as f:
                if f.read() == text:
                    return
        except FileNotFoundError:
            pass
    tmp = path + ".tmp"
    with open(tmp, "w", encoding="utf-8") as f:
        f.write(text)
    os.replace(tmp, path)


def main(argv):
    try:
        if len(argv) == 5 and argv[0] == "man" and argv[1] == "--version":
            write(argv[4], roff(parse(argv[3]), argv[2]))
        elif len(argv) >= 3 and argv[0] == "examples":
            write(argv[1], header([parse(p) for p in argv[2:]]), only_if_changed=True)
        else:
            print(__doc__.split("\n\n")[2], file=sys.stderr)
            return 2
    except (PageError, OSError) as e:
        print(f"md2man: error: {e}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
