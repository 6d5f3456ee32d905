"""A slow, readable, independent implementation of the same semantics.

It is the oracle of the equivalence tests and the plain-Python baseline of `baldwin bench`. It shares
no simulation or learning code with the kernels: only the config records and the SplitMix64 stream
definition (which both must follow to draw the same random numbers).
"""
