# The surfzone server with its job store on a named volume:
#
#   docker compose -f docker/compose.yaml up -d --build
#
# gRPC (coupling sessions, jobs, health, reflection) on 127.0.0.1:50051 and zenoh on
# 127.0.0.1:7447 of the host; the ports are published on loopback only, as the server binds
# outside a container. Publish them wider only behind a network you trust: the server has no
# authentication.
services:
  surfzone:
    build:
      context: ..
      dockerfile: docker/Dockerfile
    image: surfzone:latest
    command: ["serve", "--grpc", "0.0.0.0:50051", "--zenoh-listen", "tcp/0.0.0.0:7447", "--data", "/data", "--max-jobs", "1"]
    ports:
      - "127.0.0.1:50051:50051"
      - "127.0.0.1:7447:7447"
    volumes:
      - surfzone-data:/data
    restart: unless-stopped
    stop_grace_period: 30s
volumes:
  surfzone-data:
