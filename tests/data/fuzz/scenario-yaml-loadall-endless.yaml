# The case study (§V, docs/design.md §2) on a 32×32 building of six rooms joined by doorways: a UAV and a Flipper scout for a # The case study with two Segways (Algorithm 2): each carrier has its own barrier
# h_k(b) = P(Segway k's cell habitable) − 0.95; an action is admissible only if it is for both.
# Map: '#'Segway that must  rewallach
,