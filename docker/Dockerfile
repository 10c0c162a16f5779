# shadelab container: the builder compiles the one binary that ships (no tests, no benchmarks:
# CI runs those); the runtime is debian:12-slim with only the shared libraries that binary loads
# (ldd), copied from the builder, and a non-root user. scripts/container.sh builds and checks it
# with podman (docker works the same):
#   docker build -f docker/Dockerfile -t shadelab .
#   docker run -p 8080:8080 shadelab
FROM debian:12 AS build
WORKDIR /src
COPY scripts/install-deps.sh scripts/
RUN scripts/install-deps.sh --ship
# The whole tree (.dockerignore leaves out build trees, .git and node_modules): CMake reads the
# folders it adds even when their targets are not built, and the page in web/ is compiled in.
COPY . .
RUN cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release -DSHADELAB_BUILD_TESTS=OFF \
    && cmake --build build --target shadelab --parallel "$(nproc)" \
    && strip build/server/shadelab
# The libraries the binary loads and nothing else (OpenImageIO's packages would bring OpenCV's
# and FFmpeg's whole runtime, data and plugins with them): the ldd closure, minus what the slim
# base image has already. Each goes to its directory's real path (Debian 12's /lib is a
# symbolic link to usr/lib: copying through it would replace the link).
RUN mkdir -p /rootfs/usr/local/bin && cp build/server/shadelab /rootfs/usr/local/bin/ \
    && ldd build/server/shadelab | awk '/=> \// { print $3 }' | while read -r lib; do \
         case "$lib" in */libc.so.*|*/libm.so.*|*/libstdc++.so.*|*/libgcc_s.so.*) continue;; esac; \
         dir=$(readlink -f "$(dirname "$lib")"); mkdir -p "/rootfs$dir"; cp -L "$lib" "/rootfs$dir/"; \
       done

FROM debian:12-slim AS runtime
COPY --from=build /rootfs/ /
RUN ldconfig && useradd --system --uid 10001 --no-create-home shadelab \
    && /usr/local/bin/shadelab --version
USER 10001
ENV SHADELAB_HOST=0.0.0.0 SHADELAB_PORT=8080
EXPOSE 8080
# No curl in the image: bash's /dev/tcp asks /healthz.
HEALTHCHECK --interval=10s --timeout=3s --start-period=5s --retries=3 \
    CMD ["bash", "-c", "exec 3<>/dev/tcp/127.0.0.1/8080 && printf 'GET /healthz HTTP/1.0\\r\\n\\r\\n' >&3 && head -n1 <&3 | grep -q ' 200 '"]
ENTRYPOINT ["/usr/local/bin/shadelab", "serve"]
