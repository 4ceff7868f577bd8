# Unit tests of rbplan-rules.yml: `promtool test rules rbplan-rules.test.yml`
# (ctest: alerts.promtool_test). Each case feeds series shaped like the
# server's and says which alerts fire, and which must not.
rule_files:
  - rbplan-rules.yml
evaluation_interval: 30s

tests:
  # Plan latency: one replica's plans run past 100 ms, the other's do not.
  - interval: 1m
    input_series:
      - series: 'rbplan_plan_latency_seconds_bucket{job="rbplan",instance="slow",le="0.1"}'
        values: '0x30'
      - series: 'rbplan_plan_latency_seconds_bucket{job="rbplan",instance="slow",le="0.2"}'
        values: '0+600x30'
      - series: 'rbplan_plan_latency_seconds_bucket{job="rbplan",instance="slow",le="+Inf"}'
        values: '0+600x30'
      - series: 'rbplan_plan_latency_seconds_count{job="rbplan",instance="slow"}'
        values: '0+600x30'
      - series: 'rbplan_plan_latency_seconds_bucket{job="rbplan",instance="fast",le="0.1"}'
        values: '0+600x30'
      - series: 'rbplan_plan_latency_seconds_bucket{job="rbplan",instance="fast",le="0.2"}'
        values: '0+600x30'
      - series: 'rbplan_plan_latency_seconds_bucket{job="rbplan",instance="fast",le="+Inf"}'
        values: '0+600x30'
      - series: 'rbplan_plan_latency_seconds_count{job="rbplan",instance="fast"}'
        values: '0+600x30'
      # An idle replica with a few slow plans: too little traffic to judge.
      - series: 'rbplan_plan_latency_seconds_bucket{job="rbplan",instance="idle",le="0.1"}'
        values: '0x30'
      - series: 'rbplan_plan_latency_seconds_bucket{job="rbplan",instance="idle",le="0.2"}'
        values: '0+1x30'
      - series: 'rbplan_plan_latency_seconds_bucket{job="rbplan",instance="idle",le="+Inf"}'
        values: '0+1x30'
      - series: 'rbplan_plan_latency_seconds_count{job="rbplan",instance="idle"}'
        values: '0+1x30'
    promql_expr_test:
      - expr: rbplan:plan_latency_seconds:p99_5m{instance="slow"}
        eval_time: 20m
        exp_samples:
          - labels: 'rbplan:plan_latency_seconds:p99_5m{job="rbplan",instance="slow"}'
            value: 0.199
    alert_rule_test:
      # Not yet: the condition must hold for 10 minutes.
      - eval_time: 8m
        alertname: RbplanPlanLatencyOverBudget
        exp_alerts: []
      - eval_time: 20m
        alertname: RbplanPlanLatencyOverBudget
        exp_alerts:
          - exp_labels:
              severity: page
              job: rbplan
              instance: slow
            exp_annotations:
              summary: "plan p99 of slow above the budget + 2 ms for 10 minutes"
              runbook: "docs/OPERATIONS.md#rbplanplanlatencyoverbudget"

  # Server errors: 50 INTERNAL per 1000 OK, about 4.8 % of calls.
  - interval: 1m
    input_series:
      - series: 'rbplan_rpcs_total{job="rbplan",instance="a",method="Plan",code="OK"}'
        values: '0+1000x90'
      - series: 'rbplan_rpcs_total{job="rbplan",instance="a",method="Plan",code="INTERNAL"}'
        values: '0+50x90'
      - series: 'rbplan_rpc_errors_total{job="rbplan",instance="a",method="Plan",code="INTERNAL"}'
        values: '0+50x90'
    alert_rule_test:
      - eval_time: 70m
        alertname: RbplanErrorBudgetFastBurn
        exp_alerts:
          - exp_labels:
              severity: page
              job: rbplan
            exp_annotations:
              summary: "rbplan burns its error budget 14x too fast"
              runbook: "docs/OPERATIONS.md#rbplanerrorbudgetfastburn"
      - eval_time: 70m
        alertname: RbplanErrorBudgetSlowBurn
        exp_alerts:
          - exp_labels:
              severity: ticket
              job: rbplan
            exp_annotations:
              summary: "rbplan burns its error budget 6x too fast"
              runbook: "docs/OPERATIONS.md#rbplanerrorbudgetslowburn"
      - eval_time: 70m
        alertname: RbplanInternalErrors
        exp_alerts:
          - exp_labels:
              severity: ticket
              job: rbplan
              instance: a
              code: INTERNAL
            exp_annotations:
              summary: "a answers INTERNAL"
              runbook: "docs/OPERATIONS.md#rbplaninternalerrors"

  # The client's mistakes and admission control's refusals spend no error
  # budget; the refusals have their own alert.
  - interval: 1m
    input_series:
      - series: 'rbplan_rpcs_total{job="rbplan",instance="b",method="Plan",code="OK"}'
        values: '0+100x90'
      - series: 'rbplan_rpcs_total{job="rbplan",instance="b",method="Plan",code="RESOURCE_EXHAUSTED"}'
        values: '0+10x90'
      - series: 'rbplan_rpc_errors_total{job="rbplan",instance="b",method="Plan",code="RESOURCE_EXHAUSTED"}'
        values: '0+10x90'
      - series: 'rbplan_rpcs_total{job="rbplan",instance="b",method="UpdateBelief",code="INVALID_ARGUMENT"}'
        values: '0+20x90'
      - series: 'rbplan_rpc_errors_total{job="rbplan",instance="b",method="UpdateBelief",code="INVALID_ARGUMENT"}'
        values: '0+20x90'
    promql_expr_test:
      - expr: rbplan:rpc_errors_by_code:rate5m
        eval_time: 30m
        exp_samples:
          - labels: 'rbplan:rpc_errors_by_code:rate5m{job="rbplan",instance="b",code="RESOURCE_EXHAUSTED"}'
            value: 0.16666666666666669
          - labels: 'rbplan:rpc_errors_by_code:rate5m{job="rbplan",instance="b",code="INVALID_ARGUMENT"}'
            value: 0.33333333333333337
    alert_rule_test:
      - eval_time: 70m
        alertname: RbplanErrorBudgetFastBurn
        exp_alerts: []
      - eval_time: 70m
        alertname: RbplanErrorBudgetSlowBurn
        exp_alerts: []
      - eval_time: 70m
        alertname: RbplanInternalErrors
        exp_alerts: []
      - eval_time: 30m
        alertname: RbplanAdmissionRefusals
        exp_alerts:
          - exp_labels:
              severity: warning
              job: rbplan
              instance: b
            exp_annotations:
              summary: "b refuses more than 1 % of calls (RESOURCE_EXHAUSTED)"
              runbook: "docs/OPERATIONS.md#rbplanadmissionrefusals"

  # Sessions and session memory: one replica nearly full, one half full.
  - interval: 1m
    input_series:
      - series: 'rbplan_sessions{job="rbplan",instance="full"}'
        values: '950x20'
      - series: 'rbplan_sessions_limit{job="rbplan",instance="full"}'
        values: '1000x20'
      - series: 'rbplan_sessions{job="rbplan",instance="half"}'
        values: '500x20'
      - series: 'rbplan_sessions_limit{job="rbplan",instance="half"}'
        values: '1000x20'
      - series: 'rbplan_session_memory_reserved_bytes{job="rbplan",instance="full"}'
        values: '3900000000x20'
      - series: 'rbplan_session_memory_budget_bytes{job="rbplan",instance="full"}'
        values: '4294967296x20'
      - series: 'rbplan_session_memory_reserved_bytes{job="rbplan",instance="half"}'
        values: '100000000x20'
      - series: 'rbplan_session_memory_budget_bytes{job="rbplan",instance="half"}'
        values: '4294967296x20'
    alert_rule_test:
      - eval_time: 3m
        alertname: RbplanSessionsNearLimit
        exp_alerts: []
      - eval_time: 10m
        alertname: RbplanSessionsNearLimit
        exp_alerts:
          - exp_labels:
              severity: warning
              job: rbplan
              instance: full
            exp_annotations:
              summary: "full holds more than 90 % of --max-sessions"
              runbook: "docs/OPERATIONS.md#rbplansessionsnearlimit"
      - eval_time: 10m
        alertname: RbplanSessionMemoryNearBudget
        exp_alerts:
          - exp_labels:
              severity: warning
              job: rbplan
              instance: full
            exp_annotations:
              summary: "full has reserved more than 90 % of --session-memory-budget-mib"
              runbook: "docs/OPERATIONS.md#rbplansessionsnearlimit"

  - interval: 1m
    input_series:
      - series: 'up{job="rbplan",instance="gone"}'
        values: '1 1 0 0 0 0 0 0'
      - series: 'up{job="rbplan",instance="there"}'
        values: '1 1 1 1 1 1 1 1'
    alert_rule_test:
      - eval_time: 6m
        alertname: RbplanDown
        exp_alerts:
          - exp_labels:
              severity: page
              job: rbplan
              instance: gone
            exp_annotations:
              summary: "rbplan-server gone is not scraped"
              runbook: "docs/OPERATIONS.md#rbplandown"

  - interval: 15s
    input_series:
      # Cut from the store for two minutes, then back; the other never cut;
      # a third cut for 45 s only (a failover's length: no page).
      - series: 'rbplan_store_reachable{job="rbplan",instance="cut"}'
        values: '1 1 0x8 1 1 1'
      - series: 'rbplan_store_reachable{job="rbplan",instance="fine"}'
        values: '1x13'
      - series: 'rbplan_store_reachable{job="rbplan",instance="blip"}'
        values: '1 1 0 0 0 1x8'
    alert_rule_test:
      - eval_time: 2m15s
        alertname: RbplanStoreUnreachable
        exp_alerts:
          - exp_labels:
              severity: page
              job: rbplan
              instance: cut
            exp_annotations:
              summary: "cut cannot reach its session store"
              runbook: "docs/OPERATIONS.md#rbplanstoreunreachable"
      - eval_time: 3m
        alertname: RbplanStoreUnreachable
        exp_alerts: []
