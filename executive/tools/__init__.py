"""Commands around a run: the benchmark, the abort-everywhere sweep, the
`plan` command and the client that sends requests to a running executive."""
