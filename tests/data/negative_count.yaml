seed: 1
orchard:
  fruit:
    per_tree: -5
