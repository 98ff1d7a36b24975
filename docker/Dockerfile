# endoswarm: build with the same bootstrap script and CMake preset as CI (and run
# the tests), then a slim runtime image with only the runtime libraries.
#   docker build -f docker/Dockerfile -t endoswarm .
#   docker compose -f docker/compose.yaml up

# --- build ------------------------------------------------------------------------------
FROM debian:bookworm AS build
WORKDIR /src
COPY . .
# scripts/bootstrap installs the build dependencies (apt-get, as root here) and,
# when web/ has a lock file, the dashboard's npm packages; scripts/test builds the
# `ci` preset (warnings as errors) and runs every test, as CI does.
RUN rm -rf build \
    && scripts/bootstrap \
    && ENDOSWARM_TEST_PRESET=ci ENDOSWARM_SKIP_RUNTIME_CHECK=1 scripts/test \
    && install -D build/ci/endoswarm /out/usr/local/bin/endoswarm \
    && install -D -m 644 -t /out/usr/share/endoswarm/params controller/params/default.json controller/params/paper.json \
    && if [ -d web/dist ]; then mkdir -p /out/usr/share/endoswarm && cp -r web/dist /out/usr/share/endoswarm/web; fi

# --- runtime ----------------------------------------------------------------------------
# docker/check-runtime builds this stage's root without Docker (debootstrap) from
# the package list below, parsed from this file: keep one package per word
# between "install -y --no-install-recommends" and the next "&&".
FROM debian:bookworm-slim AS runtime
RUN apt-get update \
    && DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends \
       libbox2d2 libsqlite3-0 libspdlog1.10 libfmt9 libprometheus-cpp-core1.0 libstdc++6 ca-certificates gnuplot-nox \
    && rm -rf /var/lib/apt/lists/* \
    && groupadd --system --gid 10001 endoswarm \
    && useradd --system --uid 10001 --gid 10001 --home-dir /data --shell /usr/sbin/nologin endoswarm \
    && mkdir -p /data /usr/share/endoswarm/web \
    && chown 10001:10001 /data
COPY --from=build /out/ /
# Numeric, so that Kubernetes can check runAsNonRoot (docker/k8s, docs/cluster.md).
USER 10001:10001
VOLUME /data
EXPOSE 8080
# `endoswarm health` needs no curl: exit 0 only when /api/health answers "ok".
HEALTHCHECK --interval=30s --timeout=5s --start-period=10s --retries=3 \
  CMD ["endoswarm", "health", "--url", "http://127.0.0.1:8080"]
# SIGTERM (docker stop) lets running runs finish within --grace-s, then requeues them.
STOPSIGNAL SIGTERM
ENTRYPOINT ["endoswarm", "serve", "--bind", "0.0.0.0", "--port", "8080", \
            "--db", "/data/endoswarm.sqlite", "--web-root", "/usr/share/endoswarm/web", \
            "--grace-s", "20"]
