# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
Automatic fixes for ament lint findings that no PyPI fixer makes (used by scripts/lint_fix.sh).

    python scripts/lint_fixers.py headers PATH...     copyright header (test/test_copyright.py)
    python scripts/lint_fixers.py docstrings PATH...  D209, D213, D400/D415 (one-line summary),
                                                      D401 (pydocstyle's own suggestion), D403
    python scripts/lint_fixers.py strings PATH...     split string literals over 99 columns
    python scripts/lint_fixers.py black PATH...       black on the statements still over 99
    python scripts/lint_fixers.py dicts PATH...       dict(a=1) -> {'a': 1} (C408)

Each edits text only (comments, docstrings, the split of a literal into adjacent literals that
Python joins at compile time), so behaviour stays the same; each is idempotent.
"""

import argparse
import ast
import contextlib
import datetime
import io
from pathlib import Path
import re
import subprocess
import sys
import tokenize
import xml.etree.ElementTree as ET

REPO = Path(__file__).resolve().parents[1]
MAX_LINE = 99


def python_files(paths):
    """Return the .py files under `paths`, skipping folders that start with '.' or '_'."""
    for path in map(Path, paths):
        if path.is_file():
            yield path
            continue
        for file in sorted(path.rglob('*.py')):
            if not any(part[0] in '._' for part in file.relative_to(path).parts[:-1]):
                yield file


# --- copyright headers -------------------------------------------------------------------------

def header_lines():
    """Return the header: the maintainers of package.xml as holder, its licence."""
    root = ET.parse(REPO / 'package.xml').getroot()
    holder = root.findtext('maintainer').strip()
    licence = root.findtext('license').strip()
    year = datetime.date.today().year
    return [f'# Copyright {year} {holder}', f'# SPDX-License-Identifier: {licence}']


def add_header(file, header):
    """Put `header` at the top of `file` (after a shebang) unless it has a copyright line."""
    text = file.read_text(encoding='utf-8')
    if not text.strip():
        return False
    lines = text.splitlines(keepends=True)
    at = 1 if lines[0].startswith('#!') else 0
    head = []
    for line in lines[at:]:
        if not line.startswith('#'):
            break
        head.append(line)
    if any(line.startswith('# Copyright ') for line in head):
        return False
    lines[at:at] = [line + '\n' for line in header] + ['\n']
    file.write_text(''.join(lines), encoding='utf-8')
    return True


# --- docstrings ---------------------------------------------------------------------------------

def docstring_findings(file):
    """Return {docstring start line: {code: message}} as ament_pep257 reports them."""
    from ament_pep257.main import main as ament_pep257

    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        ament_pep257(argv=[str(file)])
    found = {}
    for line in err.getvalue().splitlines():
        match = REPORT_LINE.match(line)
        if match:
            line_no, code, message = match.groups()
            found.setdefault(int(line_no), {})[code] = f'{code}: {message}'
    return found


#: one finding as ament_pep257 prints it: `FILE:LINE in DEFINITION: CODE: MESSAGE`
REPORT_LINE = re.compile(r'^.+?:(\d+) .*?: (D\d{3}): (.*)$')

SUGGESTION = re.compile(r"perhaps '([^']+)', not '([^']+)'|\('([^']+)', not '([^']+)'\)")
NOUN_START = re.compile(r"try rephrasing \(found '(The|A|An)'\)")


def fix_docstring(token, col, codes, returns=False):
    """
    Return the docstring token's text with the findings in `codes` fixed (where it is safe).

    A function's summary that names what it gives ("The x ...", D401) becomes "Return the x
    ..." when the function returns a value (`returns`).
    """
    match = re.match(r'([rRuU]?)("""|\'\'\')(.*)\2$', token, re.S)
    if not match:
        return token
    prefix, quotes, body = match.groups()
    indent = ' ' * col
    for code in ('D401', 'D403'):
        suggestion = SUGGESTION.search(codes.get(code, ''))
        if suggestion:
            good, bad = [g for g in suggestion.groups() if g]
            if code == 'D403' and not bad.islower():
                continue  # a CamelCase name (SensorReading): a person rewords it
            body = re.sub(r'^(\s*)' + re.escape(bad) + r'\b', lambda m: m.group(1) + good, body,
                          count=1)
    found = NOUN_START.search(codes.get('D401', ''))
    if found and returns:
        body = re.sub(r'^(\s*)' + found.group(1) + r'\b', lambda m: m.group(1) + 'Return '
                      + found.group(1).lower(), body, count=1)
    lines = body.split('\n')
    summary = [i for i, line in enumerate(lines) if line.strip()]
    if ('D400' in codes or 'D415' in codes) and summary and 'D205' not in codes:
        first = summary[0]
        one_line = first + 1 == len(lines) or not lines[first + 1].strip()
        if one_line and not lines[first].rstrip().endswith(('.', '?', '!')):
            lines[first] = lines[first].rstrip() + '.'
    if 'D209' in codes and len(lines) > 1 and lines[-1].strip():
        lines[-1] = lines[-1].rstrip()
        lines.append(indent)
    if 'D213' in codes and len(lines) > 1 and lines[0].strip():
        lines[0:1] = ['', indent + lines[0].lstrip()]
    return prefix + quotes + '\n'.join(lines) + quotes


def value_returning_docstrings(text):
    """Return the docstring lines of the functions in `text` that return a value."""
    lines = set()
    for node in ast.walk(ast.parse(text)):
        if not isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)) or not node.body:
            continue
        doc = node.body[0]
        if not (isinstance(doc, ast.Expr) and isinstance(doc.value, ast.Constant)
                and isinstance(doc.value.value, str)):
            continue
        if any(isinstance(n, ast.Return) and n.value is not None
               and not (isinstance(n.value, ast.Constant) and n.value.value is None)
               for n in own_nodes(node)):
            lines.add(doc.lineno)
    return lines


def own_nodes(function):
    """Yield the nodes of `function`'s body, not those of functions or classes inside it."""
    todo = list(function.body)
    while todo:
        node = todo.pop()
        yield node
        if not isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef,
                                 ast.Lambda)):
            todo.extend(ast.iter_child_nodes(node))


def fix_docstrings(file):
    """Apply fix_docstring to every docstring of `file` that pydocstyle reports."""
    findings = docstring_findings(file)
    if not findings:
        return False
    text = file.read_text(encoding='utf-8')
    lines = text.splitlines(keepends=True)
    edits = []
    returning = value_returning_docstrings(text)
    for tok in tokenize.generate_tokens(io.StringIO(text).readline):
        if tok.type == tokenize.STRING and tok.start[0] in findings:
            new = fix_docstring(tok.string, tok.start[1], findings.pop(tok.start[0]),
                                tok.start[0] in returning)
            if new != tok.string:
                edits.append((tok.start, tok.end, new))
    for (r0, c0), (r1, c1), new in reversed(edits):
        before = lines[r0 - 1][:c0]
        after = lines[r1 - 1][c1:]
        lines[r0 - 1:r1] = [before + new + after]
    if edits:
        file.write_text(''.join(lines), encoding='utf-8')
    return bool(edits)


# --- long string literals -----------------------------------------------------------------------

def split_point(body, room, fstring):
    """Return an index i so that body[:i] ends with a space and fits `room`, or None."""
    depth = 0
    best = None
    i = 0
    while i < len(body) and i < room:
        ch = body[i]
        if fstring and ch in '{}':
            if body[i:i + 2] in ('{{', '}}'):
                i += 2
                continue
            depth += 1 if ch == '{' else -1
        elif ch == '\\':
            i += 2
            continue
        elif ch == ' ' and depth == 0 and 0 < i < len(body) - 1:
            best = i + 1
        i += 1
    return best


def split_strings(file):
    """Split one-line string literals inside brackets that run past MAX_LINE at a space."""
    changed = False
    for _ in range(500):  # one literal per pass; lines move after each split
        text = file.read_text(encoding='utf-8')
        lines = text.splitlines(keepends=True)
        depth = 0
        edit = None
        for tok in tokenize.generate_tokens(io.StringIO(text).readline):
            if tok.type == tokenize.OP and tok.string in '([{':
                depth += 1
            elif tok.type == tokenize.OP and tok.string in ')]}':
                depth -= 1
            if tok.type != tokenize.STRING or depth == 0 or tok.start[0] != tok.end[0]:
                continue
            row, col = tok.start
            if len(lines[row - 1].rstrip('\n')) <= MAX_LINE or tok.end[1] < MAX_LINE - 2:
                continue
            match = re.match(r'([a-zA-Z]*)(["\'])(.*)\2$', tok.string, re.S)
            if not match or match.group(3).startswith(match.group(2) * 2) or col > MAX_LINE - 30:
                continue
            prefix, quote, body = match.groups()
            room = MAX_LINE - col - len(prefix) - 2
            at = split_point(body, room, 'f' in prefix.lower())
            if at is None:
                continue
            first = prefix + quote + body[:at] + quote
            rest = prefix + quote + body[at:] + quote
            edit = (row, col, tok.end[1], first, rest)
            break
        if edit is None:
            return changed
        row, col, end, first, rest = edit
        line = lines[row - 1]
        lines[row - 1] = line[:col] + first + '\n' + ' ' * col + rest + line[end:]
        file.write_text(''.join(lines), encoding='utf-8')
        changed = True
    return changed


def dict_literals(file):
    """Rewrite dict(a=1, b=x) as {'a': 1, 'b': x} (flake8-comprehensions' C408), layout kept."""
    text = file.read_text(encoding='utf-8')
    calls = []
    for node in ast.walk(ast.parse(text)):
        if (isinstance(node, ast.Call) and isinstance(node.func, ast.Name)
                and node.func.id == 'dict' and not node.args
                and all(k.arg is not None for k in node.keywords)):
            calls.append(node)
    if not calls:
        return False
    lines = text.splitlines(keepends=True)
    starts = [0]
    for line in lines:
        starts.append(starts[-1] + len(line))
    edits = []  # (offset, old length, new text), applied from the end
    for call in calls:
        begin = starts[call.lineno - 1] + call.col_offset
        end = starts[call.end_lineno - 1] + call.end_col_offset
        edits.append((begin, len('dict('), '{'))
        edits.append((end - 1, 1, '}'))
        for keyword in call.keywords:
            at = starts[keyword.lineno - 1] + keyword.col_offset
            name_end = text.index('=', at + len(keyword.arg)) + 1
            edits.append((at, name_end - at, f"'{keyword.arg}': "))
    for offset, length, new in sorted(edits, reverse=True):
        text = text[:offset] + new + text[offset + length:]
    file.write_text(text, encoding='utf-8')
    return True


def black_long_lines(file):
    """Let black (-S: quotes kept) re-wrap only the statements whose lines run past MAX_LINE."""
    lines = file.read_text(encoding='utf-8').splitlines()
    ranges = [f'{n}-{n}' for n, line in enumerate(lines, 1) if len(line) > MAX_LINE]
    if not ranges:
        return False
    argv = [sys.executable, '-m', 'black', '-q', '-S', '-l', str(MAX_LINE),
            '--target-version', 'py311']
    for line_range in ranges:
        argv += ['--line-ranges', line_range]
    subprocess.run(argv + [str(file)], check=True)
    return file.read_text(encoding='utf-8').splitlines() != lines


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.strip().splitlines()[0])
    parser.add_argument('fix', choices=('headers', 'docstrings', 'strings', 'black', 'dicts'))
    parser.add_argument('paths', nargs='+')
    args = parser.parse_args(argv)
    header = header_lines()
    changed = 0
    for file in python_files(args.paths):
        if args.fix == 'headers':
            changed += add_header(file, header)
        elif args.fix == 'docstrings':
            runs = 0
            while runs < 3 and fix_docstrings(file):  # a fix can uncover another finding
                runs += 1
            changed += runs > 0
        elif args.fix == 'dicts':
            changed += dict_literals(file)
        elif args.fix == 'strings':
            changed += split_strings(file)
        else:
            changed += black_long_lines(file)
    print(f'lint_fixers {args.fix}: {changed} files changed', file=sys.stderr)
    return 0


if __name__ == '__main__':
    sys.exit(main())
