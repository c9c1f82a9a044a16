# rockex services in one image: `docker build -f deploy/docker/Dockerfile .`
# from the repository root (compose.yaml does this). A build stage with the
# Debian build dependencies of deploy/setup.sh compiles the service binaries
# and the rockex CLI; the runtime stage is bookworm-slim with only the shared
# libraries they link (checked by tests/system/deploy against ldd) and the
# binaries. One image, the service is chosen by the command.
# Targets:
#   runtime   (the default, last) the binaries compiled in the build stage
#   prebuilt  the same runtime with binaries built outside, from a context
#             that has them in bin/ (deploy/docker/image.sh --prebuilt
#             build/bin stages it: no second compile, e.g. in CI)
ARG DEBIAN_RELEASE=bookworm

FROM debian:${DEBIAN_RELEASE}-slim AS runtime-base
ARG DEBIAN_FRONTEND=noninteractive
# rockex-runtime-packages: the libraries the binaries link (libddsc0debian
# brings iceoryx and OpenSSL with it).
RUN apt-get update \
 && apt-get install -y --no-install-recommends \
      libddsc0debian libbox2d2 libfmt9 libnlopt0 \
      libpng16-16 libprotobuf32 libspdlog1.10 zlib1g libstdc++6 \
 && rm -rf /var/lib/apt/lists/*
COPY deploy/docker/healthcheck.sh /usr/local/bin/rockex-healthcheck
COPY deploy/docker/cyclonedds-multicast.xml deploy/docker/cyclonedds-unicast.xml /etc/rockex/
RUN useradd --system --uid 10001 --home-dir /var/lib/rockex --create-home rockex \
 && mkdir -p /models /recordings /var/cache/rockex \
 && chown rockex:rockex /models /recordings /var/cache/rockex
USER rockex
WORKDIR /var/lib/rockex
ENV CYCLONEDDS_URI=file:///etc/rockex/cyclonedds-multicast.xml \
    ROCKEX_DOMAIN=0 \
    ROCKEX_LOG_LEVEL=info \
    XDG_CACHE_HOME=/var/cache/rockex
VOLUME ["/models", "/recordings", "/var/cache/rockex"]
CMD ["rockex", "--help"]

# Binaries built elsewhere. BuildKit and podman build only the stages a target
# needs; Docker's legacy builder (DOCKER_BUILDKIT=0) builds every stage before
# the target, so it needs `--target runtime` for the full build.
FROM runtime-base AS prebuilt
COPY bin/ /usr/local/bin/

FROM debian:${DEBIAN_RELEASE} AS build
ARG DEBIAN_FRONTEND=noninteractive
# rockex-build-packages (keep in step with deploy/setup.sh; the tools for
# tests, plots and the npm reader are left out: the image runs services).
RUN apt-get update \
 && apt-get install -y --no-install-recommends \
      build-essential cmake pkg-config git \
      cyclonedds-dev cyclonedds-tools \
      libeigen3-dev libnlopt-cxx-dev \
      libprotobuf-dev protobuf-compiler \
      libspdlog-dev libbox2d-dev \
      libcli11-dev nlohmann-json3-dev libboost-dev \
      libgtest-dev libgmock-dev libbenchmark-dev \
      libpng-dev zlib1g-dev libssl-dev \
 && rm -rf /var/lib/apt/lists/*
WORKDIR /src
COPY . .
# ROCKEX_NATIVE=OFF: the image must run on CPUs other than the build host's.
# GTest and Benchmark are found by the top-level CMakeLists but not built.
# RelWithDebInfo (-O2, as CI and deploy/setup.sh build; stripped below):
# Release's -O3 trips GCC 12's -Wstringop-overflow under -Werror (common/rig).
ARG BUILD_TYPE=RelWithDebInfo
# JOBS: parallel compile jobs (default: every core).
ARG JOBS=
RUN cmake -S /src -B /build -DCMAKE_BUILD_TYPE=${BUILD_TYPE} -DROCKEX_NATIVE=OFF \
 && cmake --build /build -j"${JOBS:-$(nproc)}" --target \
      rockex rockex-model_server rockex-rig_sim rockex-arm_driver rockex-mocap_bridge \
      rockex-estimator rockex-optimizer rockex-recorder \
 && strip --strip-unneeded /build/bin/*

FROM runtime-base AS runtime
COPY --from=build /build/bin/ /usr/local/bin/
