#!/usr/bin/env python3
"""Checks Utilities/long-functions.py on small C++ files it writes: what counts as a function, how long it is,
and when the check fails. Exits 1 with the first wrong answer."""
import os
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
SCRIPT = os.path.join(HERE, "long-functions.py")


def body(lines):
    return "".join(f"  x += {i};\n" for i in range(lines))


CASES = {
    # A free function of 14 lines from its name to its closing brace; ITK's return type line is not counted.
    "free.cxx": ("int\nFree(int x)\n{\n" + body(10) + "  return x;\n}\n", [("Free", 14)]),
    # A member of a class template, a lambda inside it (counted with it), braces in strings and comments.
    "member.hxx": (
        "template <typename T>\nvoid\nFilter<T>::GenerateData()\n{\n  const auto f = [&](int a) {\n"
        + body(4)
        + '  };\n  const char * s = "{{{";\n  // }}}\n  /* { */\n}\n',
        [("Filter<T>::GenerateData", 12)],
    ),
    # Inline members of a class in a namespace; a data table is not a function; a control block is part of one.
    "class.h": (
        "namespace a\n{\nclass C\n{\npublic:\n  int\n  Get() const\n  {\n    return 1;\n  }\n\nprivate:\n"
        "  int m{ 0 };\n};\nconst int table[] = {\n  1,\n  2,\n};\nvoid\nF()\n{\n  if (true)\n  {\n  }\n}\n}\n",
        [("Get", 4), ("F", 6)],
    ),
    # A constructor with an initialiser list, a preprocessor line with a brace.
    "ctor.cxx": (
        "#define OPEN {\nWidget::Widget(int v)\n  : m_V(v)\n  , m_W{ v }\n{\n" + body(3) + "}\n",
        [("Widget::Widget", 8)],
    ),
}


def run(arguments):
    result = subprocess.run([sys.executable, SCRIPT] + arguments, capture_output=True, text=True)
    return result.returncode, result.stdout


def main():
    with tempfile.TemporaryDirectory() as folder:
        for name, (text, _) in CASES.items():
            with open(os.path.join(folder, name), "w") as f:
                f.write(text)
        code, out = run(["--list", "0", folder])
        found = sorted((line.split()[2], int(line.split()[0])) for line in out.splitlines() if line[:1] == " ")
        expected = sorted(function for _, functions in CASES.values() for function in functions)
        if code != 0 or found != expected:
            print(f"listed {found}, expected {expected} (exit {code})\n{out}")
            return 1
        # The limit: 14 lines pass a limit of 14 and fail one of 13; an allowed entry lets it stay at its length.
        free = os.path.join(folder, "free.cxx")
        allowed = os.path.join(folder, "allowed.txt")
        checks = [([], 0, 0), (["--limit", "14"], 0, 0), (["--limit", "13"], 0, 1)]
        checks += [(["--limit", "5", "--allowed", allowed], cap, expect) for cap, expect in ((14, 0), (13, 1))]
        for arguments, cap, expect in checks:
            with open(allowed, "w") as f:
                f.write(f"# functions left to split\n{os.path.relpath(free, os.path.dirname(HERE))} Free {cap}\n")
            code, out = run(arguments + [free])
            if code != expect:
                print(f"{arguments}: exit {code}, expected {expect}\n{out}")
                return 1
    print("long-functions.py: all cases right")
    return 0


if __name__ == "__main__":
    sys.exit(main())
