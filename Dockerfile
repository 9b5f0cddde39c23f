# armlab for a class: CPU only, offline once built, one published port, runs as uid 1000.
#
#   docker build -t armlab .
#   docker run -d --name armlab --restart unless-stopped --cpus 2 -p 8000:8000 armlab
#   # then open http://<server>:8000/ ; docker ps says "healthy" a few seconds after the start
#
# Workers and the session limit follow the container's CPU quota (--cpus); any setting of
# app/web/settings.py is an environment variable ARMLAB_<FIELD>, e.g.
#   docker run -d --cpus 2 -e ARMLAB_MAX_SESSIONS=100 -p 8000:8000 armlab
# The test suite in the same image, plus the test tools (browser tests skip: no chromium):
#   docker build --target test -t armlab-test . && docker run --rm armlab-test
#
# The base is a tag; for a byte-for-byte rebuild pin it by digest (docker pull python:3.11-slim,
# then docker image inspect -f '{{index .RepoDigests 0}}' python:3.11-slim):
#   docker build --build-arg BASE=python:3.11-slim@sha256:<digest> -t armlab .
# The Python packages are pinned by constraints.txt (README, "Reproducible installs").
ARG BASE=python:3.11-slim

# --- base: the system library the wheels need (Pinocchio's links libgomp), the user that
# serves, and numba's cache in a directory that user owns (numba only uses a cache it can
# write; the kernels are compiled into it below, as that user).
FROM ${BASE} AS base
ENV PYTHONDONTWRITEBYTECODE=1 \
    PYTHONUNBUFFERED=1 \
    PIP_NO_CACHE_DIR=1 \
    PIP_DISABLE_PIP_VERSION_CHECK=1 \
    VIRTUAL_ENV=/opt/armlab \
    PATH=/opt/armlab/bin:$PATH \
    NUMBA_CACHE_DIR=/var/cache/armlab/numba
RUN apt-get update \
    && DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends libgomp1 \
    && apt-get clean && rm -rf /var/lib/apt/lists/* /var/cache/apt/*.bin \
    && useradd --uid 1000 --user-group --create-home --shell /usr/sbin/nologin armlab \
    && install -d -o armlab -g armlab "$NUMBA_CACHE_DIR"

# --- deps: the runtime dependencies of pyproject.toml at the versions of constraints.txt in
# a venv, without what only a C++ build needs: the cmeel packages under Pinocchio ship
# Boost's and Eigen's headers (~200 MB), static libraries and CMake/pkg-config files. A wheel
# cannot hold symlinks, so their libfoo.so, libfoo.so.6 and libfoo.so.6.0.5 are three copies
# of one file: the copies become the symlinks a C++ install makes (~45 MB).
FROM base AS deps
COPY pyproject.toml constraints.txt /tmp/armlab/
RUN python -m venv "$VIRTUAL_ENV" \
    && python -c "import tomllib; print('\n'.join(tomllib.load(open('/tmp/armlab/pyproject.toml', 'rb'))['project']['dependencies']))" > /tmp/armlab/requirements.txt \
    && pip install -c /tmp/armlab/constraints.txt -r /tmp/armlab/requirements.txt \
    && cd "$(python -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])')" \
    && rm -rf cmeel.prefix/include cmeel.prefix/lib/cmake cmeel.prefix/lib64/cmake \
              cmeel.prefix/lib/pkgconfig cmeel.prefix/lib64/pkgconfig cmeel.prefix/share/cmake \
    && find . -name '*.a' -delete \
    && find cmeel.prefix/lib cmeel.prefix/lib64 -maxdepth 1 -type f -name 'lib*.so*' -exec md5sum {} + \
       | awk '{ print $1, length($2), $2 }' | sort -k1,1 -k2,2nr \
       | awk '$1 == h { print keep, $3; next } { h = $1; keep = $3 }' \
       | while read -r keep copy; do \
           if [ "$(dirname "$keep")" = "$(dirname "$copy")" ]; then ln -sf "$(basename "$keep")" "$copy"; fi; \
         done \
    && python -c "import pinocchio, coal, mujoco, numba, scipy.linalg"

# --- app: what ships. The sources are root's and read-only to the server; the kernels are
# compiled here by the user that serves, so a container starts without compiling.
FROM base AS app
COPY --from=deps /opt/armlab /opt/armlab
WORKDIR /app
COPY pyproject.toml constraints.txt README.md ./
COPY app ./app
COPY labs ./labs
COPY static ./static
COPY assets ./assets
RUN pip install --no-deps -e . \
    && pip check \
    && rm -rf armlab.egg-info build \
    && python -m compileall -q app labs
USER armlab
RUN python -c "from app.web.worker import warm_up; warm_up()"
EXPOSE 8000
# Healthy = /api/health answers 200 with a worker alive. This engine may predate HEALTHCHECK
# --start-interval, so the probe runs every 3 s (about 40 ms of CPU each); failures in the first
# 60 s do not count, the first success says healthy.
HEALTHCHECK --interval=3s --timeout=3s --start-period=60s --retries=3 \
    CMD ["python", "-I", "-S", "-c", "import http.client, json, os; c = http.client.HTTPConnection('127.0.0.1', int(os.environ.get('ARMLAB_PORT', '8000')), timeout=2); c.request('GET', '/api/health'); r = c.getresponse(); raise SystemExit(0 if r.status == 200 and json.loads(r.read())['ok'] else 1)"]
CMD ["armlab", "serve", "--host", "0.0.0.0"]

# --- test: the same image plus the test tools and tests/ (not shipped; build with --target.
# The legacy builder, without BuildKit, builds this stage on the way to the default one too).
FROM app AS test
USER root
RUN pip install -c constraints.txt -e ".[test]" && pip check && rm -rf armlab.egg-info build
COPY tests ./tests
USER armlab
ENV RUFF_CACHE_DIR=/tmp/ruff-cache
CMD ["python", "-m", "pytest", "-p", "no:cacheprovider"]

# --- runtime (the default target): the app stage as it is.
FROM app AS runtime
