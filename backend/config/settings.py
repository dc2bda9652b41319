"""Django settings, every one from the environment (documented in docs/configuration.md).

With no variables set this is the single-machine default: SQLite and files under
``./var``, and a real Celery worker on kombu's filesystem broker (no server needed).
"""

from __future__ import annotations

from pathlib import Path

import dj_database_url

from config.env import ConfigError, env_bool, env_float, env_int, env_list, env_rate, env_str

BASE_DIR = Path(__file__).resolve().parents[2]
VAR_DIR = Path(env_str("BUYOFU_VAR_DIR", str(BASE_DIR / "var")))

DEBUG = env_bool("DJANGO_DEBUG", False)
SECRET_KEY = env_str("DJANGO_SECRET_KEY", "")
if not SECRET_KEY:
    if not env_bool("BUYOFU_DEV_DEFAULTS", True):
        raise ConfigError("DJANGO_SECRET_KEY must be set when BUYOFU_DEV_DEFAULTS is false")
    SECRET_KEY = "buyofu-single-machine-default-not-for-production"
ALLOWED_HOSTS = env_list("DJANGO_ALLOWED_HOSTS", ["localhost", "127.0.0.1", "[::1]", "testserver"])
CSRF_TRUSTED_ORIGINS = env_list("DJANGO_CSRF_TRUSTED_ORIGINS", [])

INSTALLED_APPS = [
    "django.contrib.admin",
    "django.contrib.auth",
    "django.contrib.contenttypes",
    "django.contrib.sessions",
    "django.contrib.messages",
    "django.contrib.staticfiles",
    "rest_framework",
    "rest_framework.authtoken",
    "django_filters",
    "drf_spectacular",
    "drf_spectacular_sidecar",  # Swagger UI's files, pinned, served from our static files
    "accounts",
    "archive",
    "symbols",
    "notations",
    "exchange",
    "web",
]

MIDDLEWARE = [
    "django.middleware.security.SecurityMiddleware",
    "django.contrib.sessions.middleware.SessionMiddleware",
    "django.middleware.locale.LocaleMiddleware",
    "django.middleware.common.CommonMiddleware",
    "django.middleware.csrf.CsrfViewMiddleware",
    "django.contrib.auth.middleware.AuthenticationMiddleware",
    "django.contrib.messages.middleware.MessageMiddleware",
    "django.middleware.clickjacking.XFrameOptionsMiddleware",
]

ROOT_URLCONF = "config.urls"
WSGI_APPLICATION = "config.wsgi.application"

TEMPLATES = [
    {
        "BACKEND": "django.template.backends.django.DjangoTemplates",
        "DIRS": [],
        "APP_DIRS": True,
        "OPTIONS": {
            "context_processors": [
                "django.template.context_processors.request",
                "django.contrib.auth.context_processors.auth",
                "django.contrib.messages.context_processors.messages",
            ]
        },
    }
]

DATABASES = {
    "default": dj_database_url.parse(
        env_str("DATABASE_URL", f"sqlite:///{VAR_DIR / 'buyofu.sqlite3'}"),
        conn_max_age=env_int("DATABASE_CONN_MAX_AGE", 60, minimum=0),
    )
}
# A kept connection is checked before each request and task reuses it, so a database
# that restarted costs a reconnect, not an error (docs/reliability.md).
DATABASES["default"]["CONN_HEALTH_CHECKS"] = True
if DATABASES["default"]["ENGINE"].endswith("sqlite3"):
    # The single-machine default takes concurrent uploads and worker writes (issue 10):
    # WAL lets readers run beside the one writer; IMMEDIATE takes the write lock when a
    # transaction begins, so two transactions never deadlock upgrading a read lock
    # (SQLite answers that at once with "database is locked", whatever the timeout);
    # a writer waits up to BUYOFU_SQLITE_BUSY_TIMEOUT seconds for the lock.
    DATABASES["default"].setdefault("OPTIONS", {}).update(
        {
            "timeout": env_int("BUYOFU_SQLITE_BUSY_TIMEOUT", 30, minimum=1),
            "transaction_mode": "IMMEDIATE",
            "init_command": "PRAGMA journal_mode=WAL;",
        }
    )
DEFAULT_AUTO_FIELD = "django.db.models.BigAutoField"

AUTH_PASSWORD_VALIDATORS = [
    {"NAME": "django.contrib.auth.password_validation.MinimumLengthValidator"},
]

LANGUAGE_CODE = "en"
LANGUAGES = [("en", "English"), ("ja", "日本語")]
TIME_ZONE = "UTC"
USE_I18N = True
# The web front end's catalogue first: its words win over the same msgids in other apps.
LOCALE_PATHS = [BASE_DIR / "backend" / "web" / "locale"]
USE_TZ = True

STATIC_URL = "/static/"
STATIC_ROOT = VAR_DIR / "static"
MEDIA_URL = "/media/"
MEDIA_ROOT = Path(env_str("BUYOFU_MEDIA_ROOT", str(VAR_DIR / "media")))

# Storage: local files by default; S3-compatible through django-storages when set.
_S3_BUCKET = env_str("BUYOFU_S3_BUCKET", "")
if _S3_BUCKET:
    STORAGES = {
        "default": {
            "BACKEND": "storages.backends.s3.S3Storage",
            "OPTIONS": {
                "bucket_name": _S3_BUCKET,
                "endpoint_url": env_str("BUYOFU_S3_ENDPOINT_URL", "") or None,
                "region_name": env_str("BUYOFU_S3_REGION", "") or None,
                "file_overwrite": False,
            },
        },
        "staticfiles": {"BACKEND": "django.contrib.staticfiles.storage.StaticFilesStorage"},
    }
else:
    STORAGES = {
        "default": {"BACKEND": "django.core.files.storage.FileSystemStorage"},
        "staticfiles": {"BACKEND": "django.contrib.staticfiles.storage.StaticFilesStorage"},
    }

# Uploads: the size limit is ours (413); Django's own limits stay out of the way of files.
BUYOFU_MAX_UPLOAD_BYTES = env_int("BUYOFU_MAX_UPLOAD_BYTES", 1024**3, minimum=1)
DATA_UPLOAD_MAX_MEMORY_SIZE = env_int(
    "DJANGO_DATA_UPLOAD_MAX_MEMORY_SIZE", 10 * 1024**2, minimum=1024
)
FILE_UPLOAD_MAX_MEMORY_SIZE = 2 * 1024**2
FILE_UPLOAD_TEMP_DIR = env_str("BUYOFU_UPLOAD_TEMP_DIR", "") or None
# The limit is enforced while the body streams in (archive/uploads.py); larger files go
# to a temporary file, never into memory.
FILE_UPLOAD_HANDLERS = [
    "archive.uploads.SizeLimitUploadHandler",
    "django.core.files.uploadhandler.MemoryFileUploadHandler",
    "django.core.files.uploadhandler.TemporaryFileUploadHandler",
]
# Uploads larger than this are read in a process of their own (archive/reader_process.py),
# so the web process keeps its size whatever the upload's.
BUYOFU_UPLOAD_INLINE_READ_BYTES = env_int(
    "BUYOFU_UPLOAD_INLINE_READ_BYTES", 16 * 1024**2, minimum=0
)

LOGIN_URL = "/accounts/login/"
LOGIN_REDIRECT_URL = "/"

REST_FRAMEWORK = {
    "DEFAULT_AUTHENTICATION_CLASSES": [
        "accounts.authentication.ExpiringTokenAuthentication",
        "rest_framework.authentication.SessionAuthentication",
    ],
    "DEFAULT_PERMISSION_CLASSES": ["rest_framework.permissions.IsAuthenticatedOrReadOnly"],
    "DEFAULT_PARSER_CLASSES": [
        "archive.parsers.JSONParser",
        "archive.parsers.FormParser",
        "rest_framework.parsers.MultiPartParser",
    ],
    "DEFAULT_PAGINATION_CLASS": "archive.pagination.Pagination",
    "PAGE_SIZE": env_int("BUYOFU_PAGE_SIZE", 20, minimum=1),
    "DEFAULT_FILTER_BACKENDS": [
        "django_filters.rest_framework.DjangoFilterBackend",
        "rest_framework.filters.SearchFilter",
        "archive.filters.StrictOrderingFilter",
    ],
    "DEFAULT_THROTTLE_CLASSES": [
        "rest_framework.throttling.AnonRateThrottle",
        "rest_framework.throttling.UserRateThrottle",
    ],
    "DEFAULT_THROTTLE_RATES": {
        "anon": env_rate("BUYOFU_THROTTLE_ANON", "60/minute"),
        "user": env_rate("BUYOFU_THROTTLE_USER", "1200/minute"),
    },
    # The client address is REMOTE_ADDR, or the entry this many proxies from the end of
    # X-Forwarded-For: never what the client itself put there (accounts/throttles.py).
    "NUM_PROXIES": env_int("BUYOFU_TRUSTED_PROXIES", 0, minimum=0),
    "DEFAULT_SCHEMA_CLASS": "archive.schema.ApiSchema",
    "EXCEPTION_HANDLER": "archive.errors.exception_handler",
    "TEST_REQUEST_DEFAULT_FORMAT": "json",
}

SPECTACULAR_SETTINGS = {
    "TITLE": "Buyo-fu Archive API",
    "DESCRIPTION": (
        "Motion-capture archive: upload captures, segment them into motion primitives per"
        " body part (Yukawa, Obara & Tamamoto 2004), read runs, curves, primitives and scores."
        " Boundaries are 0-based frame indices at the capture's own rate meaning 'a new"
        " primitive starts here'; times are seconds."
    ),
    "VERSION": "1.0.0",
    # /api/docs/ loads Swagger UI from our own static files (drf-spectacular-sidecar,
    # pinned in constraints.txt), never from a CDN: it works without internet.
    "SWAGGER_UI_DIST": "SIDECAR",
    "SWAGGER_UI_FAVICON_HREF": "SIDECAR",
    "REDOC_DIST": "SIDECAR",
    # no online validator badge: Swagger UI would ask validator.swagger.io for it
    "SWAGGER_UI_SETTINGS": {"deepLinking": True, "validatorUrl": None},
    "SERVE_INCLUDE_SCHEMA": False,
    "COMPONENT_SPLIT_REQUEST": True,
    # The models' choice sets by name (their labels differ from the upload form's, so
    # unnamed they collide and get hashed names; `check --deploy` warns on that).
    "ENUM_NAME_OVERRIDES": {
        "VisibilityEnum": "archive.models.Visibility",
        "RunKindEnum": "archive.models.RunKind",
    },
}

CACHES = {"default": {"BACKEND": "django.core.cache.backends.locmem.LocMemCache"}}
_CACHE_URL = env_str("BUYOFU_CACHE_URL", "")
if _CACHE_URL:
    CACHES = {
        "default": {
            "BACKEND": "django.core.cache.backends.redis.RedisCache",
            "LOCATION": _CACHE_URL,
        }
    }

# Celery: Redis in production; kombu's filesystem transport on one machine.
_BROKER_DIR = VAR_DIR / "broker"
CELERY_BROKER_URL = env_str("CELERY_BROKER_URL", "filesystem://")
CELERY_BROKER_TRANSPORT_OPTIONS: dict[str, object] = {}
if CELERY_BROKER_URL.startswith("filesystem://"):
    for sub in ("out", "processed", "control"):
        (_BROKER_DIR / sub).mkdir(parents=True, exist_ok=True)
    CELERY_BROKER_TRANSPORT_OPTIONS = {
        "data_folder_in": str(_BROKER_DIR / "out"),
        "data_folder_out": str(_BROKER_DIR / "out"),
        "processed_folder": str(_BROKER_DIR / "processed"),
        "control_folder": str(_BROKER_DIR / "control"),
        "store_processed": False,
    }
BUYOFU_RUN_LEASE_SECONDS = env_int("BUYOFU_RUN_LEASE_SECONDS", 900, minimum=1)
# Sending a task never holds up a web request for long: connects time out, one retry.
# A run whose task could not be sent stays queued and the sweep sends it later.
BUYOFU_BROKER_CONNECT_TIMEOUT_SECONDS = env_float(
    "BUYOFU_BROKER_CONNECT_TIMEOUT_SECONDS", 2.0, minimum=0.1
)
CELERY_BROKER_CONNECTION_TIMEOUT = BUYOFU_BROKER_CONNECT_TIMEOUT_SECONDS
CELERY_TASK_PUBLISH_RETRY_POLICY = {
    "max_retries": 1,
    "interval_start": 0,
    "interval_step": 0.2,
    "interval_max": 0.2,
}
if CELERY_BROKER_URL.startswith(("redis://", "rediss://")):
    CELERY_BROKER_TRANSPORT_OPTIONS = {
        # an unacknowledged message (its worker died) comes back after the run's lease,
        # not kombu's default hour
        "visibility_timeout": BUYOFU_RUN_LEASE_SECONDS,
        "socket_connect_timeout": BUYOFU_BROKER_CONNECT_TIMEOUT_SECONDS,
        # a publish on a connection the broker dropped silently fails instead of waiting
        "socket_timeout": 30,
    }
CELERY_TASK_IGNORE_RESULT = True
CELERY_TASK_ACKS_LATE = True
CELERY_WORKER_PREFETCH_MULTIPLIER = 1
CELERY_TASK_REJECT_ON_WORKER_LOST = True
CELERY_TASK_ALWAYS_EAGER = False
CELERY_BROKER_CONNECTION_RETRY_ON_STARTUP = True
BUYOFU_TASK_SOFT_TIME_LIMIT = env_int("BUYOFU_TASK_SOFT_TIME_LIMIT", 600, minimum=1)
BUYOFU_TASK_TIME_LIMIT = env_int("BUYOFU_TASK_TIME_LIMIT", 660, minimum=1)
BUYOFU_RUN_LEASE_SECONDS = env_int("BUYOFU_RUN_LEASE_SECONDS", 900, minimum=1)
# Sign-in attempts (login form and POST /api/auth/token/): all per client address, failed
# ones per username; over either, 429 with Retry-After. API tokens expire after this many
# seconds (0: never).
BUYOFU_THROTTLE_LOGIN_ADDRESS = env_rate("BUYOFU_THROTTLE_LOGIN_ADDRESS", "30/minute")
BUYOFU_THROTTLE_LOGIN_ACCOUNT = env_rate("BUYOFU_THROTTLE_LOGIN_ACCOUNT", "10/hour")
BUYOFU_TOKEN_MAX_AGE_SECONDS = env_int("BUYOFU_TOKEN_MAX_AGE_SECONDS", 0, minimum=0)
# The sweep (archive.execution.sweep, run by every worker): runs whose lease expired are
# sent again (or failed after the last attempt); queued runs never handed to the broker
# are sent.
BUYOFU_RUN_MAX_ATTEMPTS = env_int("BUYOFU_RUN_MAX_ATTEMPTS", 3, minimum=1)
BUYOFU_SWEEP_SECONDS = env_float("BUYOFU_SWEEP_SECONDS", 30.0, minimum=0.1)
# For fault-injection tests only: sleep this long after each body part of a run, so a
# test can kill a worker mid-run. 0 (no sleep) everywhere else.
BUYOFU_RUN_PART_DELAY_SECONDS = env_float("BUYOFU_RUN_PART_DELAY_SECONDS", 0.0, minimum=0.0)
BUYOFU_DEMO_LOGIN = env_bool("BUYOFU_DEMO_LOGIN", False)
# Archive imports (exchange.importer): a member larger than this uncompressed, or members
# adding up to more (a decompression bomb), and archives of more members are refused.
BUYOFU_ARCHIVE_MAX_MEMBER_BYTES = env_int("BUYOFU_ARCHIVE_MAX_MEMBER_BYTES", 2 * 1024**3, minimum=1)
BUYOFU_ARCHIVE_MAX_TOTAL_BYTES = env_int("BUYOFU_ARCHIVE_MAX_TOTAL_BYTES", 8 * 1024**3, minimum=1)
BUYOFU_ARCHIVE_MAX_MEMBERS = env_int("BUYOFU_ARCHIVE_MAX_MEMBERS", 100_000, minimum=1)
BUYOFU_SCORE_DEFAULT_TOLERANCE_S = env_float(
    "BUYOFU_SCORE_DEFAULT_TOLERANCE_S", 10 / 30, minimum=0.0
)

# HTTPS behind a TLS-terminating proxy (deploy/nginx/buyofu.conf.template sets
# X-Forwarded-Proto itself, whatever the client sent). Production defaults only: with the
# development defaults (`make run`) the site stays plain HTTP on loopback.
_PRODUCTION = not env_bool("BUYOFU_DEV_DEFAULTS", True)
SESSION_COOKIE_SECURE = env_bool("DJANGO_SECURE_COOKIES", _PRODUCTION)
CSRF_COOKIE_SECURE = SESSION_COOKIE_SECURE
SECURE_SSL_REDIRECT = env_bool("DJANGO_SECURE_SSL_REDIRECT", _PRODUCTION)
SECURE_HSTS_SECONDS = env_int(
    "DJANGO_SECURE_HSTS_SECONDS", 365 * 24 * 3600 if _PRODUCTION else 0, minimum=0
)
SECURE_HSTS_INCLUDE_SUBDOMAINS = env_bool("DJANGO_SECURE_HSTS_INCLUDE_SUBDOMAINS", _PRODUCTION)
SECURE_HSTS_PRELOAD = env_bool("DJANGO_SECURE_HSTS_PRELOAD", _PRODUCTION)
if env_bool("DJANGO_BEHIND_TLS_PROXY", _PRODUCTION):
    # only safe when every request comes through a proxy that overwrites this header
    SECURE_PROXY_SSL_HEADER = ("HTTP_X_FORWARDED_PROTO", "https")

LOGGING = {
    "version": 1,
    "disable_existing_loggers": False,
    "handlers": {"console": {"class": "logging.StreamHandler"}},
    "root": {"handlers": ["console"], "level": env_str("BUYOFU_LOG_LEVEL", "WARNING")},
}
