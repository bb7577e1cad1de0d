# A master and three slaves as containers. The sample data (scripts/prepare-data
# puts it in ./data) is mounted read-only; submit from the host with
#   build/client/vrc orbit cranium/cranium.nhdr --master tcp://127.0.0.1:5555 --frames 35 --step-deg 5 --out out/compose
# (the volume path is relative to the master's data root, /data).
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
  slave-1:
    <<: *vrc
    command: ["vrc-slave", "--config", "/etc/vrc/compose.toml", "--name", "slave-1"]
    depends_on: [master]
  slave-2:
    <<: *vrc
    command: ["vrc-slave", "--config", "/etc/vrc/compose.toml", "--name", "slave-2"]
    depends_on: [master]
  slave-3:
    <<: *vrc
    command: ["vrc-slave", "--config", "/etc/vrc/compose.toml", "--name", "slave-3"]
    depends_on: [master]
