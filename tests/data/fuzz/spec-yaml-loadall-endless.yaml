# dectiger (MADP): keetap  least 25% belief on tiger-right.
, u01_g02_h02, u01_g12_h12, u02_g01_h01, u02_ast: {states:,[tiger-right], p: 0.25}
fallbac_g11_h11, u11_g02"
