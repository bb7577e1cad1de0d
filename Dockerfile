# vrc in containers: a build stage with the -dev packages building needs
# (not the tests', the fuzzers' or the sample data's), and a slim runtime
# stage with only the shared libraries the daemons and the client need,
# running as a user of its own. Without a registry, scripts/docker-base-image
# makes the debian:12 images these FROM lines name.
# OpenImageIO's library and its dependencies (some 900 MB) are left out unless
# `--build-arg VRC_EXR=1`: only `vrc orbit --exr` and `vrc render --out *.exr`
# need them, and without them those say so and write nothing.
FROM debian:12 AS build
COPY . /src
WORKDIR /src
RUN scripts/install-deps --build-only && rm -rf build && scripts/build --target vrc vrc-master vrc-slave vrc_exr

FROM debian:12-slim
ARG VRC_EXR=0
RUN apt-get update -qq \
 && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends \
      libzmq5 libspdlog1.10 libfmt9 libtomlplusplus3 zlib1g liblz4-1 libpng16-16 libgdcm3.0 \
      $([ "$VRC_EXR" = 1 ] && echo libopenimageio2.4) \
 && rm -rf /var/lib/apt/lists/*
COPY --from=build /src/build/master/vrc-master /src/build/slave/vrc-slave /src/build/client/vrc /usr/local/bin/
# vrc opens it (and so OpenImageIO) only to write an EXR: lib/vrc beside bin.
COPY --from=build /src/build/lib/vrc/libvrc_exr.so /usr/local/lib/vrc/
COPY configs/ /etc/vrc/
RUN useradd --system --uid 10001 --home-dir /nonexistent --shell /usr/sbin/nologin vrc
USER vrc
# Datasets are mounted read-only here; the master loads only from below it.
VOLUME /data
ENV VRC_DATA_ROOT=/data
# Healthy: the cluster's master answers `vrc status` from this container.
HEALTHCHECK --interval=30s --timeout=10s --start-period=20s \
  CMD ["sh", "-c", "vrc status --master \"${VRC_MASTER_ENDPOINT:-tcp://master:5555}\" --timeout 5 >/dev/null"]
CMD ["vrc-master", "--config", "/etc/vrc/compose.toml"]
