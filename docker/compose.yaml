# docker compose -f docker/compose.yaml up
# The API and dashboard on http://127.0.0.1:8080, data in the named volume
# endoswarm-data. Set ENDOSWARM_TOKEN to require a bearer token for mutations.
services:
  endoswarm:
    build:
      context: ..
      dockerfile: docker/Dockerfile
    image: endoswarm:latest
    ports:
      - "127.0.0.1:8080:8080"
    volumes:
      - endoswarm-data:/data
    environment:
      ENDOSWARM_TOKEN: ${ENDOSWARM_TOKEN:-}
    # Longer than --grace-s so running runs can finish or be requeued cleanly.
    stop_grace_period: 30s
    restart: unless-stopped

volumes:
  endoswarm-data:
