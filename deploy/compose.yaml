# N replicas of `armlab serve` behind nginx, on one machine (or a swarm):
#   ARMLAB_JOIN_CODE=K7Q2XD docker compose -f deploy/compose.yaml up --build --scale armlab=4
# Students open http://<this machine>:8080/?code=K7Q2XD. One replica per core uses the machine:
# each serves its students from one interpreter (see the README, "Serving beyond one machine").
services:
  armlab:
    build: ..
    command: [".venv/bin/armlab", "serve", "--host", "0.0.0.0", "--port", "8080", "--grace", "25"]
    environment:
      ARMLAB_JOIN_CODE: ${ARMLAB_JOIN_CODE:?set the class's join code, e.g. ARMLAB_JOIN_CODE=K7Q2XD}
    healthcheck:
      test: ["CMD", ".venv/bin/python", "-c",
             "import urllib.request; urllib.request.urlopen('http://127.0.0.1:8080/healthz', timeout=3)"]
      interval: 10s
      timeout: 5s
      retries: 3
      start_period: 60s              # the lessons are checked and warmed up before the port opens
    stop_grace_period: 30s           # SIGTERM: no new students, the connected ones finish (--grace 25)
    deploy:
      replicas: 2
    restart: unless-stopped

  proxy:
    image: nginx:1.27
    ports:
      - "8080:8080"
    volumes:
      - ./nginx/armlab.conf:/etc/nginx/conf.d/default.conf:ro
    depends_on:
      armlab:
        condition: service_healthy
    healthcheck:
      test: ["CMD", "curl", "-fsS", "http://127.0.0.1:8080/healthz"]
      interval: 10s
      timeout: 5s
      retries: 3
    restart: unless-stopped
