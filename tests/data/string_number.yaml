seed: 1
orchard:
  spacing_m: wide
