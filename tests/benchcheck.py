"""Shared by the tests of bench/ scripts: load a script as a module; print and count checks.

    from benchcheck import load_bench, check, finish
    sa = load_bench("speed_accuracy")
    check("name", ok, "detail")   # prints 'ok   name: detail' or 'FAIL name: detail'
    finish()                      # exit 1 if any check failed, else 0"""
import importlib.util
import os
import sys

_here = os.path.dirname(os.path.abspath(__file__))
_failures = 0


def load_bench(name):
    spec = importlib.util.spec_from_file_location(name, os.path.join(_here, "..", "bench", name + ".py"))
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def check(name, ok, detail):
    global _failures
    print(f"{'ok  ' if ok else 'FAIL'} {name}: {detail}")
    _failures += not ok


def finish():
    sys.exit(1 if _failures else 0)
