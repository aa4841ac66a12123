"""Reference implementations the tests compare the package against, written independently of it."""
