"""Sample surfaces and mesh-file reading for the demo, the tests and the benchmarks.

Not part of the extension: the build leaves this package out of the zip, and nothing in
``core``, ``operators`` or ``panels`` imports it.
"""
