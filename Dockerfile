# vrc in containers: a build stage with the -dev packages, and a slim runtime
# stage with only the shared libraries the daemons and the client need.
FROM debian:12 AS build
COPY . /src
WORKDIR /src
RUN scripts/install-deps && rm -rf build && scripts/build

FROM debian:12-slim
RUN apt-get update -qq \
 && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends \
      libzmq5 libspdlog1.10 libfmt9 libtomlplusplus3 zlib1g libpng16-16 libopenimageio2.4 \
 && rm -rf /var/lib/apt/lists/*
COPY --from=build /src/build/master/vrc-master /src/build/slave/vrc-slave /src/build/client/vrc /usr/local/bin/
# vrc opens it (and so OpenImageIO) only to write an EXR: lib/vrc beside bin.
COPY --from=build /src/build/common/libvrc_exr.so /usr/local/lib/vrc/
COPY configs/ /etc/vrc/
# Datasets are mounted read-only here; the master loads only from below it.
VOLUME /data
ENV VRC_DATA_ROOT=/data
CMD ["vrc-master", "--config", "/etc/vrc/compose.toml"]
