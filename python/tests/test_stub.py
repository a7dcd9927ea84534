"""The type stub python/visnav.pyi names exactly the module's public functions and classes, with
their parameters, so an IDE shows what the module has."""
import ast
import inspect
import os
import unittest

import visnav

SOURCE = os.environ.get("VISNAV_SOURCE_DIR",
                        os.path.join(os.path.dirname(__file__), "..", ".."))
STUB = os.path.join(SOURCE, "python", "visnav.pyi")


def stub_signatures():
    """{name: [parameter names]} of the stub's top-level functions and Simulation's methods."""
    with open(STUB, encoding="utf-8") as f:
        tree = ast.parse(f.read())
    out = {}
    for node in tree.body:
        if isinstance(node, ast.FunctionDef):
            out[node.name] = [a.arg for a in node.args.args]
        elif isinstance(node, ast.ClassDef) and node.name == "Simulation":
            out["Simulation"] = None
            for m in node.body:
                if isinstance(m, ast.FunctionDef) and not m.name.startswith("__"):
                    prop = any(isinstance(d, ast.Name) and d.id == "property"
                               for d in m.decorator_list)
                    out["Simulation." + m.name] = "property" if prop else [
                        a.arg for a in m.args.args][1:]
    return out


def module_parameters(f):
    """Parameter names from a pybind11 docstring's first line: name(a: T, b: T = ...) -> R."""
    first = f.__doc__.splitlines()[0]
    inside = first[first.index("(") + 1:first.rindex(") ->")]
    names, depth, current = [], 0, ""
    for ch in inside + ",":
        depth += ch in "([{"
        depth -= ch in ")]}"
        if ch == "," and depth == 0:
            if current.strip():
                names.append(current.split(":")[0].strip())
            current = ""
        else:
            current += ch
    return [n for n in names if n != "self"]


class StubTest(unittest.TestCase):
    def test_the_stub_names_every_public_function_with_its_parameters(self):
        stub = stub_signatures()
        public = {n for n, v in vars(visnav).items()
                  if not n.startswith("_") and (inspect.isbuiltin(v) or inspect.isclass(v))}
        self.assertEqual(public, {n for n in stub if "." not in n})
        methods = {n for n, v in vars(visnav.Simulation).items() if not n.startswith("_")}
        self.assertEqual(methods, {n.split(".")[1] for n in stub if n.startswith("Simulation.")})
        for name, params in stub.items():
            if params is None:
                continue
            owner, _, attr = name.rpartition(".")
            if params == "property":
                self.assertIsInstance(getattr(visnav.Simulation, attr), property, name)
                continue
            f = getattr(visnav.Simulation, attr) if owner else getattr(visnav, name)
            with self.subTest(name=name):
                self.assertEqual(module_parameters(f), params)


if __name__ == "__main__":
    unittest.main()
