# armlab for a class: CPU only, offline once built, one published port.
#   docker build -t armlab .
#   docker run -p 8000:8000 armlab          # then open http://<server>:8000/
FROM python:3.11-slim

ENV PYTHONDONTWRITEBYTECODE=1 \
    PYTHONUNBUFFERED=1 \
    PIP_NO_CACHE_DIR=1 \
    PIP_DISABLE_PIP_VERSION_CHECK=1

WORKDIR /app
COPY . /app
# The same install as the README's first command (playwright comes as a Python
# package only: no browser is downloaded, the image does not run the browser tests).
# The warm-up compiles the numba kernels into the image (numba's cache beside the
# modules), so a container's workers start without compiling.
RUN python -m pip install -e ".[test]" \
    && python -c "from app.web.worker import warm_up; warm_up()" \
    && useradd --create-home --uid 1000 armlab
USER armlab

EXPOSE 8000
HEALTHCHECK --interval=30s --timeout=10s --start-period=60s --retries=3 \
    CMD ["python", "-c", "import sys, urllib.request; r = urllib.request.urlopen('http://127.0.0.1:8000/api/health', timeout=8); sys.exit(0 if r.status == 200 else 1)"]
CMD ["armlab", "serve", "--host", "0.0.0.0"]
