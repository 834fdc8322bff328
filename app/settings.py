"""Service settings from the environment (prefix ``FMAX_``), pydantic-settings."""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path
from typing import Literal

from pydantic import Field, field_validator
from pydantic_settings import BaseSettings, SettingsConfigDict


class Settings(BaseSettings):
    model_config = SettingsConfigDict(env_prefix="FMAX_", env_file=None, extra="ignore")

    host: str = "127.0.0.1"
    port: int = 8000
    data_dir: Path = Field(default=Path("var"), description="where the job database lives")
    db_path: Path | None = Field(default=None, description="SQLite job store; default data_dir/jobs.sqlite")
    dask_scheduler: str | None = Field(default=None, description="tcp://host:port: run jobs on a Dask cluster")
    dask_fallback: Literal["queue", "local"] = Field(
        default="queue", description="while the Dask scheduler is unreachable: keep jobs queued, or run them on the local pool")
    dask_namespace: str = Field(default="fmax", pattern=r"^[A-Za-z0-9_.-]{1,40}$",
                                description="prefix of this service's task keys, events and datasets on the cluster")
    job_chunk_cases: int = Field(default=100, ge=1, le=1000,
                                 description="cases per chunk of a shoulder batch or sweep (chunks run in parallel)")
    workers: int = Field(default=2, ge=1, le=64, description="process-pool size for background jobs")
    max_body_bytes: int = Field(default=1_048_576, ge=1024)
    max_history_points: int = Field(default=5001, ge=11)
    max_sweep_points: int = Field(default=100_000, ge=1)
    max_queued_jobs: int = Field(default=100, ge=1)
    max_active_jobs_per_owner: int = Field(default=50, ge=1, description="queued + running jobs one owner may have (429 beyond)")
    job_wall_time_s: float = Field(default=3600.0, gt=0)
    api_keys: str | None = Field(default=None, description="comma-separated API keys; unset: open access")
    allowed_hosts: str = Field(
        default="127.0.0.1,localhost,[::1],testserver",
        description="comma-separated Host header values accepted (TrustedHost); '*' accepts any",
    )
    cors_origins: str = Field(default="", description="comma-separated origins allowed by CORS; empty: no CORS")
    request_timeout_s: float = Field(default=60.0, gt=0, description="a request still computing after this gets 503")
    log_level: str = "INFO"
    job_retention_days: float = Field(default=30.0, gt=0, description="finished jobs are removed this long after they finished")
    max_sync_work: int = Field(default=5_000_000, ge=1000,
                               description="work budget of one synchronous request (points x modes x time steps x table rows); above it: 422, use a job")
    session_secret: str | None = Field(default=None, description="signs the HTML pages' session cookie; default derived from FMAX_API_KEYS")
    session_max_age_s: int = Field(default=8 * 3600, ge=60, description="lifetime of the HTML pages' session cookie")

    rule_data: Path | None = Field(
        default=None, description="IACS UR I2 tables (same TOML schema as core/data/iacs_ur_i2.toml), e.g. a "
        "verified copy; validated at start-up; unset: the bundled, unverified tables")

    @field_validator("rule_data")
    @classmethod
    def _rule_data_valid(cls, v: Path | None) -> Path | None:
        if v is not None:
            from core.rules.data import load_rule_data  # raises RuleDataError (a ValueError) naming the key

            load_rule_data(v)
        return v

    @staticmethod
    def split(value: str) -> list[str]:
        return [v.strip() for v in value.split(",") if v.strip()]

    @property
    def job_db(self) -> Path:
        return self.db_path or (self.data_dir / "jobs.sqlite")


@lru_cache
def get_settings() -> Settings:
    return Settings()
