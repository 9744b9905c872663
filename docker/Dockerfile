# surfzone in a container: the `surfzone` binary on a slim Debian, serving coupling sessions and
# jobs (`surfzone serve`) by default. Build from the repository's root:
#
#   docker build -f docker/Dockerfile -t surfzone .
#
# Any other subcommand runs the same way, e.g. a bundled scene, its output on the host:
#
#   docker run --rm --user "$(id -u)" -v "$PWD/out:/out" surfzone run /opt/surfzone/scenes/dambreak2d.xml --out /out/dambreak2d
#
# and the job client against a server started with docker/compose.yaml (TLS and tokens: the
# certificates and the tokens file come from a volume at /etc/surfzone; docs/security.md says
# how to make them):
#
#   SURFZONE_TOKEN_FILE=docker/secrets/lab.token surfzone submit examples/scenes/dambreak2d.xml \
#       --server https://localhost:50051 --ca docker/secrets/tls/ca.pem
#
# The runtime image carries Mesa's Vulkan drivers, so `--backend gpu` works on the CPU through
# lavapipe inside any container, and on a real GPU where the host passes one in (the host's
# Vulkan ICD and device nodes, e.g. the NVIDIA container toolkit with
# NVIDIA_DRIVER_CAPABILITIES=compute,graphics).

# --- build ------------------------------------------------------------------------------------
# The workspace's rust-version is 1.95 (Cargo.toml); protoc comes from the protoc-bin-vendored
# crate, so the build needs no system protobuf package.
FROM rust:1.95-bookworm AS build
WORKDIR /src
COPY Cargo.toml Cargo.lock rustfmt.toml ./
COPY proto proto
COPY server server
COPY client-sdk client-sdk
COPY examples examples
COPY tests tests
RUN cargo build --release --locked --bin surfzone \
    && cp target/release/surfzone /usr/local/bin/

# --- run --------------------------------------------------------------------------------------
FROM debian:bookworm-slim
RUN apt-get update \
    && apt-get install -y --no-install-recommends ca-certificates libvulkan1 mesa-vulkan-drivers tini \
    && rm -rf /var/lib/apt/lists/* \
    && useradd --system --create-home --home-dir /home/surfzone surfzone \
    && mkdir -p /data && chown surfzone /data
COPY --from=build /usr/local/bin/surfzone /usr/local/bin/
COPY examples/scenes /opt/surfzone/scenes
USER surfzone
# wgpu's Vulkan loader wants a runtime directory; jobs and their files live under /data (mount a
# volume there, or a job submitted before a restart is lost with the container).
ENV XDG_RUNTIME_DIR=/tmp
VOLUME ["/data"]
# 50051: gRPC (coupling, jobs, health, reflection); 7447: zenoh (the coupling data plane, where
# it is turned on).
EXPOSE 50051 7447
# tini forwards `docker stop`'s SIGTERM: the server drains (health NOT_SERVING, no new work,
# running jobs checkpoint and are queued to run on at the next start, sessions closed) and exits
# 0. Jobs stored under /data survive it.
ENTRYPOINT ["/usr/bin/tini", "--", "surfzone"]
# Inside a container the server must listen on all interfaces for the published ports to reach
# it, and off the loopback `serve` asks for TLS and tokens: the certificate, its key, the CA and
# the tokens file are read from /etc/surfzone (a read-only volume). zenoh is off (surfzone's zenoh
# has no TLS; the windows go over gRPC): add `--zenoh-listen tcp/0.0.0.0:7447 --insecure` only on
# a network you trust.
CMD ["serve", "--grpc", "0.0.0.0:50051", "--tls-cert", "/etc/surfzone/tls/server.pem", "--tls-key", "/etc/surfzone/tls/server.key", "--tokens", "/etc/surfzone/tokens.txt", "--zenoh-listen", "none", "--data", "/data"]
# The health service needs no token; the server's certificate must name localhost.
HEALTHCHECK --interval=30s --timeout=10s --start-period=30s --retries=3 \
    CMD ["surfzone", "health", "--server", "https://localhost:50051", "--ca", "/etc/surfzone/tls/ca.pem"]
