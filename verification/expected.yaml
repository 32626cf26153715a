# The project's proof suite: the verdict every property must get on every spec in the repo.
# `python -m verification.suite` runs them and fails on any difference; CI runs it.
# A verdict changing is a decision to review, never a side effect: edit this file in the same
# commit as the spec or prover change that causes it, and say why.
specs:
  spec/visors:
    # The FM paper's architecture: everything is proved for all depths.
    default: proved
  spec/visors_conops2022:
    # The 2022 ConOps collision-avoidance logic: the chief's auto-switch without approval lets
    # both members be active, and both fly a CAM when neither judges itself responsible for a
    # link loss (README, "Two published designs, compared by proof").
    default: proved
    violated:
      - formation.never_both_active
      - formation.never_both_maneuvering
      - formation.never_both_maneuvering_both_autonomous
      - regimes.offnominal_roles
