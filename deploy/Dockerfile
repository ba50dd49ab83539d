# The graspbench binary in a small image, for the Kubernetes Job in deploy/k8s/ (or any
# container scheduler). Build from the repository's root:
#   docker build -f deploy/Dockerfile -t graspbench:latest .
# Stage 1 compiles with the Rust toolchain; stage 2 keeps only the binary on Debian slim.
# The scene, the paper's objects and the fonts are built into the binary. .git is not copied
# (.dockerignore), so the image's manifests carry no commit: shards and their merge must come
# from one image, which the merge checks (version and commit, here none).
FROM rust:1-bookworm AS build
WORKDIR /src
COPY . .
RUN cargo build --release --locked --bin graspbench

FROM debian:bookworm-slim
RUN useradd --create-home --uid 1000 graspbench
COPY --from=build /src/target/release/graspbench /usr/local/bin/graspbench
USER graspbench
WORKDIR /home/graspbench
ENTRYPOINT []
CMD ["graspbench", "--help"]
