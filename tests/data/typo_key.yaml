seed: 1
orchard:
  fruit:
    per_tre: 10
