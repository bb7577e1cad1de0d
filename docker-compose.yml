# A master and any number of slaves as containers, built once from the
# Dockerfile (without a registry, scripts/docker-base-image first), and a
# client to submit from. Prepare the sample data into ./data first
# (scripts/prepare-data); it is mounted read-only as the master's data root.
#   docker-compose up -d --scale slave=3
#   VRC_UID=$(id -u) docker-compose run --rm client vrc orbit cranium/cranium.nhdr \
#       --master tcp://master:5555 --frames 35 --step-deg 5 --out /out/orbit
# or submit from the host: the master is published on 127.0.0.1:5555.
x-vrc: &vrc
  build: .
  image: vrc:latest
  volumes:
    - ./configs:/etc/vrc:ro
    - ./data:/data:ro
  restart: unless-stopped

services:
  master:
    <<: *vrc
    command: ["vrc-master", "--config", "/etc/vrc/compose.toml"]
    ports:
      - "127.0.0.1:5555:5555"
  # Scaled copies differ only in their host names (the container ids): each
  # takes its name from its host name and is reached at tcp://HOSTNAME:5561.
  slave:
    <<: *vrc
    command: ["vrc-slave", "--config", "/etc/vrc/compose.toml", "--name-from-host"]
    depends_on: [master]
  # Not started by `up`: `docker-compose run --rm client vrc ...` writes into ./out.
  client:
    <<: *vrc
    profiles: ["client"]
    user: "${VRC_UID:-10001}"
    volumes:
      - ./configs:/etc/vrc:ro
      - ./out:/out
    working_dir: /out
    environment:
      VRC_MASTER_ENDPOINT: tcp://master:5555
    command: ["vrc", "--help"]
    restart: "no"
    depends_on: [master]
