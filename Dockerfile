# fmax: ship-ice ramming loads service (TP 12734E)
# Stage 1 builds the wheel from the source tree; stage 2 installs only that wheel (with the pinned
# constraints): the image runs the installed package, no source checkout, no --app-dir.
FROM python:3.11-slim AS build

ENV PIP_NO_CACHE_DIR=1 \
    PIP_DISABLE_PIP_VERSION_CHECK=1

WORKDIR /src
COPY pyproject.toml README.md ./
COPY core ./core
COPY app ./app
COPY templates ./templates
RUN pip wheel --no-cache-dir --no-deps --wheel-dir /wheels .

FROM python:3.11-slim

ENV PYTHONDONTWRITEBYTECODE=1 \
    PYTHONUNBUFFERED=1 \
    PIP_NO_CACHE_DIR=1 \
    PIP_DISABLE_PIP_VERSION_CHECK=1 \
    FMAX_HOST=0.0.0.0 \
    FMAX_DATA_DIR=/var/lib/fmax

ARG FMAX_BUILD_COMMIT=unknown
ENV FMAX_BUILD_COMMIT=$FMAX_BUILD_COMMIT

WORKDIR /srv/fmax
# WeasyPrint (the report PDF) needs pango and its fonts
# hadolint ignore=DL3008
RUN apt-get update && apt-get install -y --no-install-recommends libpango-1.0-0 libpangoft2-1.0-0 libharfbuzz-subset0 fonts-dejavu-core \
    && rm -rf /var/lib/apt/lists/*
RUN useradd --system --uid 10001 --home-dir /srv/fmax --shell /usr/sbin/nologin fmax \
    && mkdir -p /var/lib/fmax && chown fmax /var/lib/fmax

COPY constraints.txt /tmp/constraints.txt
COPY --from=build /wheels /wheels
RUN pip install --no-cache-dir -c /tmp/constraints.txt /wheels/fmax-*.whl

USER 10001
EXPOSE 8000
HEALTHCHECK --interval=30s --timeout=5s --start-period=20s --retries=3 \
    CMD ["python", "-c", "import sys, urllib.request; sys.exit(0 if urllib.request.urlopen('http://127.0.0.1:8000/healthz', timeout=4).status == 200 else 1)"]
CMD ["fmax", "serve", "--host", "0.0.0.0", "--port", "8000"]
