"""Runs every Python example of docs/python.md, in order, in one namespace (as a notebook would),
so the page cannot go stale. VISNAV_DOCS_QUICK shrinks the examples' sample counts.

Run by ctest (tests/CMakeLists.txt) with PYTHONPATH=<build>/python and VISNAV_SOURCE_DIR, in a
temporary working directory (the examples write run folders and models there).
"""
import os
import re
import tempfile
import unittest

SOURCE = os.environ.get("VISNAV_SOURCE_DIR",
                        os.path.join(os.path.dirname(__file__), "..", ".."))
PAGE = os.path.join(SOURCE, "docs", "python.md")


def python_blocks(text):
    """The ```python fenced blocks of a Markdown page, with their first line numbers."""
    blocks = []
    for m in re.finditer(r"^```python\n(.*?)^```$", text, flags=re.S | re.M):
        blocks.append((text.count("\n", 0, m.start()) + 2, m.group(1)))
    return blocks


class DocsTest(unittest.TestCase):
    def test_every_example_of_the_python_page_runs(self):
        with open(PAGE, encoding="utf-8") as f:
            blocks = python_blocks(f.read())
        self.assertGreaterEqual(len(blocks), 5)
        os.environ["VISNAV_DOCS_QUICK"] = "1"
        namespace = {"__name__": "__docs__"}
        cwd = os.getcwd()
        with tempfile.TemporaryDirectory() as tmp:
            os.chdir(tmp)
            try:
                for line, code in blocks:
                    with self.subTest(line=line):
                        exec(compile(code, f"{PAGE}:{line}", "exec"), namespace)
            finally:
                os.chdir(cwd)


if __name__ == "__main__":
    unittest.main()
