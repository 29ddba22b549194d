# Multi-stage build of the shipevac service.
# Stage 1: build the release binary (SQLite is compiled in by sqlx; no system libsqlite).
FROM rust:1-bookworm AS build
WORKDIR /src
# Dependencies first, so code changes do not rebuild them.
COPY Cargo.toml Cargo.lock build.rs ./
RUN mkdir -p src && echo 'fn main() {}' > src/main.rs && touch src/lib.rs \
    && mkdir -p web migrations openapi && echo '{}' > openapi/openapi.json \
    && cargo build --release --locked || true
COPY src src
COPY migrations migrations
COPY openapi openapi
COPY web web
COPY examples examples
RUN touch src/main.rs src/lib.rs && cargo build --release --locked --bin shipevac

# Stage 2: a small runtime image with only the binary (the dashboard and migrations are
# embedded in it).
FROM debian:bookworm-slim
RUN apt-get update && apt-get install -y --no-install-recommends ca-certificates curl \
    && rm -rf /var/lib/apt/lists/* \
    && useradd --system --uid 10001 --home /data shipevac \
    && mkdir -p /data && chown shipevac /data
COPY --from=build /src/target/release/shipevac /usr/local/bin/shipevac
USER shipevac
WORKDIR /data
VOLUME ["/data"]
EXPOSE 8080
HEALTHCHECK --interval=15s --timeout=3s --start-period=10s --retries=3 \
    CMD curl -fsS http://127.0.0.1:8080/api/v1/health || exit 1
ENTRYPOINT ["shipevac", "serve"]
CMD ["--addr", "0.0.0.0:8080", "--db", "/data/shipevac.db", "--log-format", "json"]
