#!/usr/bin/env bash
# Make sure PostgreSQL and Redis answer on localhost for the test suite.
# Starts them when installed but stopped; installs them with apt-get when missing and
# running as root; fails loudly only when it cannot.
set -euo pipefail

pg_up() { pg_isready -q -h 127.0.0.1 -p 5432 2>/dev/null; }
redis_up() { redis-cli -h 127.0.0.1 -p 6379 ping 2>/dev/null | grep -q PONG; }
as_root() { [ "$(id -u)" = 0 ]; }
apt_install() {
  as_root || { echo "services: $* missing and not root; install it" >&2; exit 1; }
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq >/dev/null
  apt-get install -y -qq "$@" >/dev/null
}

if ! pg_up; then
  command -v pg_ctlcluster >/dev/null || apt_install postgresql
  version=$(ls /etc/postgresql 2>/dev/null | sort -V | tail -n 1)
  if [ -n "$version" ]; then
    pg_ctlcluster --skip-systemctl-redirect "$version" main start 2>/dev/null || true
  fi
  for _ in $(seq 1 30); do pg_up && break; sleep 1; done
  pg_up || { echo "services: PostgreSQL does not answer on 127.0.0.1:5432" >&2; exit 1; }
fi

if ! redis_up; then
  command -v redis-server >/dev/null || apt_install redis-server
  mkdir -p /tmp/buyofu-redis
  redis-server --daemonize yes --bind 127.0.0.1 --port 6379 --save "" --appendonly no --dir /tmp/buyofu-redis >/dev/null
  for _ in $(seq 1 30); do redis_up && break; sleep 0.5; done
  redis_up || { echo "services: Redis does not answer on 127.0.0.1:6379" >&2; exit 1; }
fi

# The test role: trust auth as postgres on this machine kind; else PGUSER/PGPASSWORD.
psql -h 127.0.0.1 -U "${PGUSER:-postgres}" -d postgres -tAc "select 1" >/dev/null \
  || { echo "services: cannot log in to PostgreSQL as ${PGUSER:-postgres}" >&2; exit 1; }
echo "services: PostgreSQL and Redis are up"
