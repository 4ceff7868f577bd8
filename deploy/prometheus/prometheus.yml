# Prometheus for the compose profile `monitoring` (docker/compose.yaml):
# scrapes rbplan-server's /metrics on the host network and evaluates
# rbplan-rules.yml. Checked by `promtool check config` (ctest label alerts).
# Behind several replicas, list each one's metrics address as a target.
global:
  scrape_interval: 15s
  evaluation_interval: 30s
rule_files:
  - rbplan-rules.yml
scrape_configs:
  - job_name: rbplan
    static_configs:
      - targets: ["127.0.0.1:9464"]
