session_recorder:
  ros__parameters:
    use_sim_time: true
    autostart: true
    output_dir: ""            # set per session (scenario runner); must not exist or be empty
    scenario_name: ""
    session_metadata: "{}"    # JSON object; scalars -> MCAP record "rehab_session", objects -> own record
    topics: [""]              # empty = all topics
    topic_regex: ""
    exclude_regex: "^/(rosout|parameter_events)$"
    split_max_bytes: 0        # bytes, 0 = never
    split_max_duration_s: 0.0 # s, 0 = never
    chunk_size_bytes: 1048576
    discovery_period_s: 0.2
    queue_depth: 5000
    poll_period_s: 0.1        # s (wall clock); 100 messages per 1 kHz topic per poll << queue_depth
