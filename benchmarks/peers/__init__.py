"""Peer implementations the benchmarks time wiperrs against (and the tests check for parity)."""
