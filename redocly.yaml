# redocly lint of the service's OpenAPI document (tests/app/test_api_redocly.py; scripts/test installs
# the pinned CLI into .ci-tools). All recommended rules apply; the findings waived are listed, each
# with its reason, in .redocly.lint-ignore.yaml.
extends:
  - recommended
apis:
  fmax:
    root: openapi.json
