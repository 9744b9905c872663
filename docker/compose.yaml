# The surfzone server with TLS, tokens and its job store on a named volume:
#
#   docker compose -f docker/compose.yaml up -d --build
#
# It reads its certificate, key, CA and tokens file from docker/secrets/ (mounted read-only at
# /etc/surfzone): make them first, as docs/security.md shows:
#
#   docker/secrets/tls/ca.pem, docker/secrets/tls/server.pem, docker/secrets/tls/server.key
#   docker/secrets/tokens.txt        (lines from `surfzone token new NAME`)
#
# gRPC (coupling sessions, jobs, health, reflection) over TLS on port 50051; every call but
# health needs a tenant's token. zenoh is off (it has no TLS here; windows go over gRPC). The
# container runs as the image's non-root user with a read-only root filesystem: only /data (the
# volume) and /tmp (memory) are writable. `surfzone serve` re-reads the tokens file on SIGHUP:
#
#   docker compose -f docker/compose.yaml kill -s HUP surfzone
services:
  surfzone:
    build:
      context: ..
      dockerfile: docker/Dockerfile
    image: surfzone:latest
    command: ["serve", "--grpc", "0.0.0.0:50051", "--tls-cert", "/etc/surfzone/tls/server.pem", "--tls-key", "/etc/surfzone/tls/server.key", "--tokens", "/etc/surfzone/tokens.txt", "--zenoh-listen", "none", "--data", "/data", "--max-jobs", "1"]
    ports:
      # On loopback here; with TLS and tokens it may be published wider ("50051:50051").
      - "127.0.0.1:50051:50051"
    volumes:
      - surfzone-data:/data
      - ./secrets:/etc/surfzone:ro
    user: surfzone
    read_only: true
    tmpfs:
      - /tmp
    cap_drop:
      - ALL
    security_opt:
      - no-new-privileges:true
    healthcheck:
      test: ["CMD", "surfzone", "health", "--server", "https://localhost:50051", "--ca", "/etc/surfzone/tls/ca.pem"]
      interval: 30s
      timeout: 10s
      start_period: 30s
      retries: 3
    restart: unless-stopped
    # The drain's time: running jobs checkpoint within --shutdown-grace (10 s by default).
    stop_grace_period: 30s
volumes:
  surfzone-data:
