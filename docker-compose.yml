# The shipevac service with a named volume for its SQLite database.
#   docker compose up --build        then open http://localhost:8080/
# For access control, put tokens (one a line) in ./secrets/tokens and uncomment the
# `secrets` parts and the --token-file argument.
services:
  shipevac:
    build: .
    image: shipevac:latest
    command: ["--addr", "0.0.0.0:8080", "--db", "/data/shipevac.db", "--log-format", "json"]
    # command: ["--addr", "0.0.0.0:8080", "--db", "/data/shipevac.db", "--log-format", "json",
    #           "--token-file", "/run/secrets/tokens"]
    ports:
      - "8080:8080"
    volumes:
      - shipevac-data:/data
    environment:
      RUST_LOG: "info,sqlx=warn"
    healthcheck:
      test: ["CMD", "curl", "-fsS", "http://127.0.0.1:8080/api/v1/health"]
      interval: 15s
      timeout: 3s
      start_period: 10s
      retries: 3
    # A SIGTERM lets running jobs go back to the queue; give it time.
    stop_grace_period: 30s
    restart: unless-stopped
    # secrets:
    #   - tokens

volumes:
  shipevac-data:

# secrets:
#   tokens:
#     file: ./secrets/tokens
