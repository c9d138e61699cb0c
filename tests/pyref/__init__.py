"""Pure-Python models of the cipher schemes, written from the seed's appendix (Dyer), textbook
Paillier and cipher.h's limb layout, independently of the C code, so the tests can check the C
library against something that did not come from it."""
