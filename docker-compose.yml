# fmax scale-out (issue 17): the service + a Dask scheduler + 2 workers, all from the one image.
#   docker build -t fmax . && docker compose up -d --scale worker=2
# Only the service has a volume: it is the only writer of its job database. The workers need the
# package installed (the image) and the scheduler's address; no shared disk, no database.
services:
  scheduler:
    image: fmax
    build: .
    command: ["dask", "scheduler", "--host", "0.0.0.0", "--port", "8786", "--dashboard-address", ":8787"]
    ports: ["8787:8787"]  # the Dask dashboard (optional)

  worker:
    image: fmax
    command: ["dask", "worker", "tcp://scheduler:8786", "--nthreads", "1", "--nworkers", "1"]
    depends_on: [scheduler]
    deploy:
      replicas: 2
    restart: unless-stopped

  service:
    image: fmax
    environment:
      FMAX_DASK_SCHEDULER: tcp://scheduler:8786
      FMAX_DASK_FALLBACK: queue  # or "local": run on the service's own pool while the scheduler is away
      FMAX_ALLOWED_HOSTS: "*"
    ports: ["8000:8000"]
    volumes: ["fmax-data:/var/lib/fmax"]
    depends_on: [scheduler]
    restart: unless-stopped

volumes:
  fmax-data:
