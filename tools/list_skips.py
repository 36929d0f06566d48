#!/usr/bin/env python3
"""Lists the CTest entries that were skipped, with the reason each printed, from the JUnit files
`ctest --output-junit` wrote (tools/test.sh). Usage: list_skips.py LABEL=FILE.xml ... ; prints one
line per skip ("LABEL: TEST: REASON") and nothing when none was skipped."""
import sys
import xml.etree.ElementTree as ET


def reason(output: str) -> str:
    lines = output.splitlines()
    for i, line in enumerate(lines):
        # GoogleTest: "file:line: Skipped" and the message on the next line.
        if line.endswith(": Skipped") and i + 1 < len(lines):
            return lines[i + 1].strip()
    for line in lines:
        if "skipped" in line.lower():
            return line.strip()
    return "(no reason printed)"


def main() -> int:
    for arg in sys.argv[1:]:
        label, _, path = arg.partition("=")
        try:
            root = ET.parse(path).getroot()
        except (OSError, ET.ParseError) as e:
            print(f"{label}: cannot read {path}: {e}", file=sys.stderr)
            return 1
        for case in root.iter("testcase"):
            if case.find("skipped") is not None:
                out = case.findtext("system-out") or ""
                print(f"{label}: {case.get('name')}: {reason(out)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
