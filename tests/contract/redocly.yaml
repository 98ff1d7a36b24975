# redocly lint (tests/contract/package.json `npm run lint`, run by scripts/test):
# the recommended rules, every one an error or a warning as Redocly ships it.
# The project publishes no licence, so the document names none.
extends:
  - recommended
rules:
  info-license: off
