# beliefguard on Debian 12: the packages of scripts/install-deps.sh (the README's set-up), the release preset.
# One image for every host of deploy/docker/compose.yml (generated from deploy/netns/topology.conf).
#   docker build -t beliefguard .
#   docker compose -f deploy/docker/compose.yml up --abort-on-container-exit
FROM debian:12

RUN apt-get update -qq && apt-get install -y -qq --no-install-recommends ca-certificates \
    && rm -rf /var/lib/apt/lists/*
WORKDIR /opt/beliefguard
COPY scripts/install-deps.sh scripts/install-deps.sh
RUN scripts/install-deps.sh && rm -rf /var/lib/apt/lists/*
COPY . .
# Only the service executables and the CLI: the image runs missions, not the test suite.
RUN rm -rf build && cmake --preset release \
    && cmake --build build/release -j"$(nproc)" --target beliefguard beliefguard-world beliefguard-agent \
       beliefguard-belief beliefguard-planner beliefguard-arbiter
ENV PATH=/opt/beliefguard/build/release/services:$PATH
ENTRYPOINT []
CMD ["beliefguard", "--help"]
