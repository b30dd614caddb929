# A "billion laughs" safety spec: each level lists the one before ten times, so the last names
# 10^9 atoms (issue 11: a 693-byte one ran for minutes at 860 MB; the depth limit is no bound).
alpha: 0.3
barrier:
  all:
    - &a0 {at_most: {states: [s0], p: 0.5}}
    - &a1 {all: [*a0, *a0, *a0, *a0, *a0, *a0, *a0, *a0, *a0, *a0]}
    - &a2 {all: [*a1, *a1, *a1, *a1, *a1, *a1, *a1, *a1, *a1, *a1]}
    - &a3 {all: [*a2, *a2, *a2, *a2, *a2, *a2, *a2, *a2, *a2, *a2]}
    - &a4 {all: [*a3, *a3, *a3, *a3, *a3, *a3, *a3, *a3, *a3, *a3]}
    - &a5 {all: [*a4, *a4, *a4, *a4, *a4, *a4, *a4, *a4, *a4, *a4]}
    - &a6 {all: [*a5, *a5, *a5, *a5, *a5, *a5, *a5, *a5, *a5, *a5]}
    - &a7 {all: [*a6, *a6, *a6, *a6, *a6, *a6, *a6, *a6, *a6, *a6]}
    - &a8 {all: [*a7, *a7, *a7, *a7, *a7, *a7, *a7, *a7, *a7, *a7]}
    - &a9 {all: [*a8, *a8, *a8, *a8, *a8, *a8, *a8, *a8, *a8, *a8]}
