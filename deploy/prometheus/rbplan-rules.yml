# Recording and alert rules for rbplan-server (docs/OPERATIONS.md, "Alerts"
# has a runbook per alert). Checked by `promtool check rules` and unit-tested
# by `promtool test rules rbplan-rules.test.yml` (ctest label alerts).
#
# The series are the server's own (docs/OPERATIONS.md, "Metrics"); every
# rule keeps the `job` and `instance` labels so that one Prometheus can watch
# several replicas.
groups:
  - name: rbplan.recording
    interval: 30s
    rules:
      # The plan latency SLO: the budget clients ask for (--default-budget,
      # 100 ms) plus the 2 ms of our latency target (docs/ARCHITECTURE.md,
      # Performance targets). One number to edit when your clients
      # plan with another budget. With the server's buckets (…, 0.05, 0.1,
      # 0.2, …) a p99 above 0.102 s means more than 1 % of plans ran past
      # 100 ms.
      - record: rbplan:plan_latency_slo_seconds
        expr: vector(0.102)
      - record: rbplan:plan_latency_seconds:p99_5m
        expr: >
          histogram_quantile(0.99,
            sum by (job, instance, le) (rate(rbplan_plan_latency_seconds_bucket[5m])))
      - record: rbplan:plan_latency_seconds:p50_5m
        expr: >
          histogram_quantile(0.5,
            sum by (job, instance, le) (rate(rbplan_plan_latency_seconds_bucket[5m])))
      - record: rbplan:plans:rate5m
        expr: sum by (job, instance) (rate(rbplan_plan_latency_seconds_count[5m]))
      # Calls per second by method and code, and the failed ones by code.
      - record: rbplan:rpcs:rate5m
        expr: sum by (job, instance, method, code) (rate(rbplan_rpcs_total[5m]))
      - record: rbplan:rpc_errors_by_code:rate5m
        expr: sum by (job, instance, code) (rate(rbplan_rpc_errors_total[5m]))
      # The error budget counts the server's failures only: not the client's
      # mistakes (INVALID_ARGUMENT, NOT_FOUND, ALREADY_EXISTS,
      # FAILED_PRECONDITION, OUT_OF_RANGE, UNAUTHENTICATED, PERMISSION_DENIED),
      # not its cancellations (CANCELLED) and not admission control's
      # refusals (RESOURCE_EXHAUSTED, alerted on by itself below).
      - record: rbplan:rpc_server_errors:ratio_rate5m
        expr: >
          sum by (job) (rate(rbplan_rpc_errors_total{code=~"INTERNAL|UNKNOWN|DATA_LOSS|UNAVAILABLE|DEADLINE_EXCEEDED|UNIMPLEMENTED|ABORTED"}[5m]))
          / sum by (job) (rate(rbplan_rpcs_total[5m]))
      - record: rbplan:rpc_server_errors:ratio_rate30m
        expr: >
          sum by (job) (rate(rbplan_rpc_errors_total{code=~"INTERNAL|UNKNOWN|DATA_LOSS|UNAVAILABLE|DEADLINE_EXCEEDED|UNIMPLEMENTED|ABORTED"}[30m]))
          / sum by (job) (rate(rbplan_rpcs_total[30m]))
      - record: rbplan:rpc_server_errors:ratio_rate1h
        expr: >
          sum by (job) (rate(rbplan_rpc_errors_total{code=~"INTERNAL|UNKNOWN|DATA_LOSS|UNAVAILABLE|DEADLINE_EXCEEDED|UNIMPLEMENTED|ABORTED"}[1h]))
          / sum by (job) (rate(rbplan_rpcs_total[1h]))
      - record: rbplan:rpc_server_errors:ratio_rate6h
        expr: >
          sum by (job) (rate(rbplan_rpc_errors_total{code=~"INTERNAL|UNKNOWN|DATA_LOSS|UNAVAILABLE|DEADLINE_EXCEEDED|UNIMPLEMENTED|ABORTED"}[6h]))
          / sum by (job) (rate(rbplan_rpcs_total[6h]))
      # Admission control's refusals (queue, deadline, session and memory
      # caps) as a share of all calls.
      - record: rbplan:rpc_refusals:ratio_rate5m
        expr: >
          sum by (job, instance) (rate(rbplan_rpc_errors_total{code="RESOURCE_EXHAUSTED"}[5m]))
          / sum by (job, instance) (rate(rbplan_rpcs_total[5m]))
      # How full the session table and the session memory budget are.
      - record: rbplan:sessions:utilization
        expr: rbplan_sessions / rbplan_sessions_limit
      - record: rbplan:session_memory:utilization
        expr: rbplan_session_memory_reserved_bytes / rbplan_session_memory_budget_bytes

  - name: rbplan.alerts
    rules:
      - alert: RbplanDown
        expr: up{job="rbplan"} == 0
        for: 2m
        labels:
          severity: page
        annotations:
          summary: "rbplan-server {{ $labels.instance }} is not scraped"
          runbook: "docs/OPERATIONS.md#rbplandown"

      - alert: RbplanStoreUnreachable
        # The replica answers gRPC health NOT_SERVING meanwhile; its load
        # balancer should have moved its sessions. Every replica at once is
        # the store itself down.
        expr: rbplan_store_reachable == 0
        for: 1m
        labels:
          severity: page
        annotations:
          summary: "{{ $labels.instance }} cannot reach its session store"
          runbook: "docs/OPERATIONS.md#rbplanstoreunreachable"

      - alert: RbplanPlanLatencyOverBudget
        # Only with traffic: a p99 over a handful of plans says little.
        expr: >
          rbplan:plan_latency_seconds:p99_5m > on() group_left() rbplan:plan_latency_slo_seconds
          and on(job, instance) rbplan:plans:rate5m > 0.1
        for: 10m
        labels:
          severity: page
        annotations:
          summary: "plan p99 of {{ $labels.instance }} above the budget + 2 ms for 10 minutes"
          runbook: "docs/OPERATIONS.md#rbplanplanlatencyoverbudget"

      # The error budget: 99.9 % of calls succeed (or fail by the client's
      # doing). Multi-window burn rates as in Google's SRE workbook: 14.4×
      # burns 2 % of a 30-day budget in an hour, 6× 5 % in six hours.
      - alert: RbplanErrorBudgetFastBurn
        expr: >
          rbplan:rpc_server_errors:ratio_rate5m > 14.4 * 0.001
          and rbplan:rpc_server_errors:ratio_rate1h > 14.4 * 0.001
        for: 2m
        labels:
          severity: page
        annotations:
          summary: "{{ $labels.job }} burns its error budget 14x too fast"
          runbook: "docs/OPERATIONS.md#rbplanerrorbudgetfastburn"
      - alert: RbplanErrorBudgetSlowBurn
        expr: >
          rbplan:rpc_server_errors:ratio_rate30m > 6 * 0.001
          and rbplan:rpc_server_errors:ratio_rate6h > 6 * 0.001
        for: 15m
        labels:
          severity: ticket
        annotations:
          summary: "{{ $labels.job }} burns its error budget 6x too fast"
          runbook: "docs/OPERATIONS.md#rbplanerrorbudgetslowburn"

      # A code the server answers only when something is wrong with it:
      # any rate of these is a bug or damaged storage, whatever the budget.
      - alert: RbplanInternalErrors
        expr: rbplan:rpc_errors_by_code:rate5m{code=~"INTERNAL|UNKNOWN|DATA_LOSS"} > 0
        for: 5m
        labels:
          severity: ticket
        annotations:
          summary: "{{ $labels.instance }} answers {{ $labels.code }}"
          runbook: "docs/OPERATIONS.md#rbplaninternalerrors"

      - alert: RbplanAdmissionRefusals
        expr: rbplan:rpc_refusals:ratio_rate5m > 0.01
        for: 10m
        labels:
          severity: warning
        annotations:
          summary: "{{ $labels.instance }} refuses more than 1 % of calls (RESOURCE_EXHAUSTED)"
          runbook: "docs/OPERATIONS.md#rbplanadmissionrefusals"

      - alert: RbplanSessionsNearLimit
        expr: rbplan:sessions:utilization > 0.9
        for: 5m
        labels:
          severity: warning
        annotations:
          summary: "{{ $labels.instance }} holds more than 90 % of --max-sessions"
          runbook: "docs/OPERATIONS.md#rbplansessionsnearlimit"
      - alert: RbplanSessionMemoryNearBudget
        expr: rbplan:session_memory:utilization > 0.9
        for: 5m
        labels:
          severity: warning
        annotations:
          summary: "{{ $labels.instance }} has reserved more than 90 % of --session-memory-budget-mib"
          runbook: "docs/OPERATIONS.md#rbplansessionsnearlimit"
