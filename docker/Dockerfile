# shadelab container: build and test in the builder, run on a slim Debian image as a non-root user.
# Packages come from the same script as the README's commands, so the two never drift.
#   docker build -f docker/Dockerfile -t shadelab .
#   docker run -p 8080:8080 shadelab
FROM debian:12 AS build
WORKDIR /src
COPY scripts/install-deps.sh scripts/
RUN scripts/install-deps.sh
COPY . .
RUN scripts/test.sh && scripts/build.sh release shadelab

FROM debian:12-slim AS runtime
COPY scripts/install-deps.sh /tmp/install-deps.sh
RUN /tmp/install-deps.sh --runtime && rm -rf /var/lib/apt/lists/* /tmp/install-deps.sh \
    && useradd --system --uid 10001 --no-create-home shadelab
COPY --from=build /src/build/release/server/shadelab /usr/local/bin/shadelab
USER shadelab
ENV SHADELAB_HOST=0.0.0.0 SHADELAB_PORT=8080
EXPOSE 8080
HEALTHCHECK --interval=10s --timeout=3s --start-period=5s --retries=3 \
    CMD curl -fsS http://127.0.0.1:8080/healthz || exit 1
ENTRYPOINT ["/usr/local/bin/shadelab", "serve"]
