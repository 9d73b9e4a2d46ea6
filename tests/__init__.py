"""The test suite is a package, so its helpers are imported one way: `from tests.clouds import …`.

pytest (rootdir-relative, prepend import mode) puts the repository root on sys.path for it;
a bare `import clouds` fails instead of loading the same helper a second time.
"""
