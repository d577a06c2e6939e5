# An Open Job Description template (the format of AWS Deadline Cloud) for an animation's frames:
# a Render step of Shards tasks, each `render --shard I/N` of the same time range (the balanced
# split every scheduler here shares), then a Join step that makes one file of the frames.
#   openjd check jobs/frames.openjd.yaml
#   openjd run jobs/frames.openjd.yaml --step Render -p Scene=scenes/showcase.toml -p Out=out
# (tests/schedulers/run.sh checks it and runs both steps locally on a small range.)
specificationVersion: jobtemplate-2023-09
name: sdf-vao frames
parameterDefinitions:
  - name: Scene
    type: PATH
    objectType: FILE
    dataFlow: IN
    description: The scene file.
  - name: Out
    type: PATH
    objectType: DIRECTORY
    dataFlow: OUT
    description: The folder of the frames and of the joined animation.
  - name: TimeRange
    type: STRING
    default: "0:2"
    description: T0:T1 seconds, T1 excluded.
  - name: Fps
    type: STRING
    default: "12"
  - name: Size
    type: STRING
    default: "320x240"
  - name: Shards
    type: INT
    default: 4
    minValue: 1
    maxValue: 1024
    description: How many tasks share the frames.
  - name: Animation
    type: STRING
    default: animation.apng
    description: The joined file in Out, .gif, .apng, .mp4 or .webm (the last two need ffmpeg).
steps:
  - name: Render
    parameterSpace:
      taskParameterDefinitions:
        - name: Shard
          type: INT
          # Tasks 1..=Shards; a task renders shard Shard - 1 (`--shard` counts from 0).
          range: "1-{{Param.Shards}}"
    script:
      actions:
        onRun:
          command: "{{Task.File.Render}}"
      embeddedFiles:
        - name: Render
          type: TEXT
          runnable: true
          data: |
            #!/bin/sh
            set -eu
            mkdir -p "{{Param.Out}}/frames"
            exec sdf-vao render "{{Param.Scene}}" --size "{{Param.Size}}" \
              --time-range "{{Param.TimeRange}}" --fps "{{Param.Fps}}" -q \
              --shard "$(({{Task.Param.Shard}} - 1))/{{Param.Shards}}" -o "{{Param.Out}}/frames/f-%04d.png"
  - name: Join
    dependencies:
      - dependsOn: Render
    script:
      actions:
        onRun:
          command: sdf-vao
          args:
            - join-frames
            - "{{Param.Out}}/frames/f-%04d.png"
            - --fps
            - "{{Param.Fps}}"
            - -q
            - -o
            - "{{Param.Out}}/{{Param.Animation}}"
