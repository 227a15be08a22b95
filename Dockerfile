# armlab in a container: the README's install (scripts/install: the project's .venv), served on
# every interface of the container, behind the class's join code (printed at start, or given):
#   docker build -t armlab . && docker run --rm -p 8080:8080 -e ARMLAB_JOIN_CODE=K7Q2XD armlab
# Several replicas behind a proxy: deploy/compose.yaml, deploy/k8s/armlab.yaml.
FROM python:3.11-slim

ENV PYTHONDONTWRITEBYTECODE=1 PYTHONUNBUFFERED=1 PIP_NO_CACHE_DIR=1
WORKDIR /app

COPY pyproject.toml README.md ./
COPY scripts ./scripts
COPY app ./app
COPY robots ./robots
COPY lessons ./lessons
RUN bash scripts/install

EXPOSE 8080
CMD [".venv/bin/armlab", "serve", "--host", "0.0.0.0", "--port", "8080"]
