"""Job files: one TOML file = one module (a weld, a step test). Load, validate, resolve.

Every key is declared in SCHEMA (fswgen.job.schema) with its type, unit (in the name), default and
allowed range, so the job-file reference (fswgen.job.reference_doc) and the validator
(fswgen.job.load, fswgen.job.checks) cannot drift apart. Errors name the file and the dotted key in
one line. A loaded Job (fswgen.job.job) hands out every value the other modules derive from it.
"""

from __future__ import annotations

from fswgen.job.schema import (
    COMMON_SCHEMA, DEFAULT_FORCE_MODEL_FACTOR, FLT32_MAX, FLT32_MIN_NORMAL, KB1_MIN, MODEL_FILE_KEYS, REFERENCE_KEYS,
    REFERENCE_OPTIONAL, REQUIRED, SAFE_DEPTH_MAX_MM, SAFE_DEPTH_MIN_MM, SAFE_DEPTH_RATE_MM_S, SCHEMA, Field, Integer,
    JobError, Number, String,
)
from fswgen.job.kind_registry import kind_names, module_kind, module_kinds
from fswgen.job.job import Guards, Job, Limits, RobotPath
from fswgen.job.checks import force_range_kN, reference_values
from fswgen.job.load import find_job, load_job, shipped_jobs, validate
from fswgen.job.reference_doc import schema_markdown
from fswgen.project import JOBS_DIR

__all__ = [
    "COMMON_SCHEMA", "DEFAULT_FORCE_MODEL_FACTOR", "FLT32_MAX", "FLT32_MIN_NORMAL", "JOBS_DIR", "KB1_MIN",
    "MODEL_FILE_KEYS", "REFERENCE_KEYS", "REFERENCE_OPTIONAL", "REQUIRED", "SAFE_DEPTH_MAX_MM", "SAFE_DEPTH_MIN_MM",
    "SAFE_DEPTH_RATE_MM_S", "SCHEMA", "Field", "Guards", "Integer", "Job", "JobError", "Limits", "Number",
    "RobotPath", "String",
    "find_job", "force_range_kN", "kind_names", "load_job", "module_kind", "module_kinds", "reference_values",
    "schema_markdown", "shipped_jobs", "validate",
]
