# Waived redocly findings, each with its reason (redocly.yaml).
# GET /healthz and GET /metrics take no input and need no key: there is no 4xx answer to document.
openapi.json:
  operation-4xx-response:
    - '#/paths/~1healthz/get/responses'
    - '#/paths/~1metrics/get/responses'
