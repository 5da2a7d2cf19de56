openapi: 3.1.0
info:
  title: PDS-FEM job daemon
  version: "1"
  description: |
    `pdsfem serve`: campaigns of impact simulations, a SQLite queue, local engine runs, results.
    JSON in and out. Errors are `{"error": {"code", "message", "field"}}`; `field` is a JSON
    pointer into the submitted campaign or the name of the offending parameter or header.
    The daemon binds 127.0.0.1 by default; bound elsewhere it requires `Authorization: Bearer
    <token>` on every path but /health and the dashboard's static files, / and /assets/ (they hold
    no data; the page asks for the token and sends it with each call; the scheme name is
    case-insensitive). Against pages of other sites: a request whose Origin is not http://HOST of
    its Host header is 403 `cross_origin`, and a daemon without a token answers only requests
    addressed to localhost, 127.0.0.0/8 or [::1] (else 403 `not_loopback`; /health excepted). Limits: 4 MiB bodies,
    chunked ones too (413), JSON depth 32 (400), 10000 points per campaign counted before
    exclusions (422), 1000 items per page, 16 KiB of request head (431), 30 s for a whole request
    (408), 512 open connections per client address and 1024 in all (503).
    Requests are parsed strictly: a query parameter the operation does not list, one given twice,
    or one whose value is not UTF-8 text without control characters is 400 naming it; integers are
    decimal digits only (no sign, space, "0x" or exponent) within the ranges below; NUL and other
    control characters in the path, the headers or a filter are 400; folded header lines, bare LF,
    both Content-Length and Transfer-Encoding, or a transfer coding other than chunked are 400. A
    known path asked with another method is 405 (with Allow). 500 is a failure nobody foresaw: its
    message carries an id that the daemon's log explains; `database_damaged` says a stored record
    failed its checksum.
servers:
  - url: http://127.0.0.1:8737
components:
  securitySchemes:
    bearer: {type: http, scheme: bearer}
  parameters:
    Id: {name: id, in: path, required: true, schema: {type: integer, minimum: 1, maximum: 999999999999999999}}
    Filter:
      name: filter
      in: query
      description: |
        Comma-separated terms FIELD OP VALUE, ANDed; OP one of = != < <= > >=. Fields:
        impactor.diameter, impactor.velocity, impactor.edge_distance, impactor.density,
        mesh.fine_spacing, mesh.coarse_spacing, plate.size.x, plate.size.y, plate.size.z, job.id,
        job.state, job.key, campaign, result.peak_force, result.hertz_peak_force,
        result.contact_time, result.broken_facets, result.crack_area, result.morphology,
        result.wall_time, result.nodes, result.steps, result.state_hash. Values are bound as SQL
        parameters. Example: `impactor.velocity>=300,impactor.diameter=2.5e-05,result.peak_force<2`.
      schema: {type: string, maxLength: 4096}
    State:
      name: state
      in: query
      schema: {$ref: "#/components/schemas/JobState"}
    Campaign:
      name: campaign
      in: query
      schema: {type: integer, minimum: 1, maximum: 999999999999999999}
  responses:
    Error:
      description: The request was refused; the body says why.
      content:
        application/json:
          schema: {$ref: "#/components/schemas/Error"}
  schemas:
    Error:
      type: object
      required: [error]
      properties:
        error:
          type: object
          required: [code, message, field]
          properties:
            code: {type: string, examples: [malformed_json, too_deep, invalid_campaign, body_too_large, bad_filter, bad_parameter, not_found, idempotency_conflict, unauthorized, storage, internal]}
            message: {type: string}
            field: {type: [string, "null"]}
    JobState:
      type: string
      enum: [QUEUED, INITIALIZING, RUNNING, COMPLETE, EXECUTOR_ERROR, SYSTEM_ERROR, CANCELING, CANCELED]
    Campaign:
      type: object
      required: [id, name, created_at, jobs, counts, progress, finished]
      properties:
        id: {type: integer}
        name: {type: string}
        created_at: {type: number, description: "s since the epoch"}
        jobs: {type: integer}
        counts:
          type: object
          description: Jobs per state (every state present).
          additionalProperties: {type: integer}
        progress: {type: number, minimum: 0, maximum: 1, description: "mean job fraction; finished jobs count 1"}
        finished: {type: boolean, description: "every job is COMPLETE, EXECUTOR_ERROR, SYSTEM_ERROR or CANCELED"}
        pictures_pending: {type: integer, description: "finished runs of the campaign whose pictures are not drawn yet"}
    Progress:
      type: object
      properties:
        fraction: {type: number}
        simulated_time: {type: [number, "null"], description: s}
        end_time: {type: [number, "null"], description: s}
        step: {type: [integer, "null"]}
        steps_per_second: {type: [number, "null"]}
        eta_seconds: {type: [number, "null"], description: "wall s"}
    Job:
      type: object
      required: [id, key, state, parameters, progress]
      properties:
        id: {type: integer}
        key: {type: string, description: "SHA-256 hex of the canonical scene, a newline and the engine version"}
        state: {$ref: "#/components/schemas/JobState"}
        parameters: {type: object, description: "the dotted scene keys this point set"}
        progress: {$ref: "#/components/schemas/Progress"}
        failures: {type: integer}
        max_attempts: {type: integer}
        reason: {type: [string, "null"], description: "why the last attempt failed"}
        created_at: {type: number}
        updated_at: {type: number}
        attempts_made: {type: integer, description: "attempts started so far"}
        last_started_at: {type: [number, "null"], description: "when the newest attempt started, s since the epoch"}
        wall_time: {type: [number, "null"], description: "the recorded result's wall time, s"}
        point:
          type: object
          description: "the scene's values (SI) of the parameters a Table 2 grid spans, whether the campaign or the base scene set them"
          properties:
            impactor.diameter: {type: [number, "null"]}
            impactor.edge_distance: {type: [number, "null"]}
            impactor.velocity: {type: [number, "null"]}
            mesh.fine_spacing: {type: [number, "null"]}
    Attempt:
      type: object
      properties:
        number: {type: integer}
        state: {type: string, enum: [INITIALIZING, RUNNING, SUCCEEDED, FAILED, CANCELED, INTERRUPTED, LOST]}
        mode: {type: [string, "null"], enum: [fresh, resume, null]}
        started_at: {type: number}
        ended_at: {type: [number, "null"]}
        exit_status: {type: [integer, "null"], description: "negative: killed by that signal"}
        reason: {type: [string, "null"]}
        last_checkpoint: {type: [string, "null"]}
        executor: {type: [string, "null"], enum: [local, slurm, null], description: "what ran the attempt"}
        handle: {type: [string, "null"], description: "the executor's name for the run: PID:START (local), the Slurm job id (slurm)"}
        executor_state: {type: [string, "null"], description: "the executor's word for the run: RUNNING, PENDING, NODE_FAIL, ..."}
    JobDetail:
      allOf:
        - $ref: "#/components/schemas/Job"
        - type: object
          properties:
            scene: {$ref: "scene.schema.json"}
            result: {type: [object, "null"], description: "the run's result.json as recorded"}
            attempts: {type: array, items: {$ref: "#/components/schemas/Attempt"}}
            campaigns: {type: array, items: {type: integer}}
            artifacts:
              type: array
              items: {type: object, properties: {name: {type: string}, size: {type: integer}}}
    DryRunReply:
      type: object
      required: [dry_run, name, points, jobs, jobs_new, jobs_reused]
      properties:
        dry_run: {const: true}
        name: {type: string}
        points: {type: integer, description: "grid points before duplicates were removed"}
        jobs:
          type: array
          items:
            type: object
            required: [key, group, parameters, existing_job, existing_state, runs_again]
            properties:
              key: {type: string}
              group: {type: integer, description: "index in /groups"}
              parameters: {type: object}
              existing_job: {type: [integer, "null"], description: "the job that already has this key"}
              existing_state: {type: [string, "null"], description: "its state"}
              runs_again: {type: boolean, description: "a submission would run it again (it ended canceled or failed, or is being canceled); otherwise it is reused"}
        jobs_new: {type: integer}
        jobs_reused: {type: integer}
    Events:
      type: object
      required: [generation, changed, campaigns, running]
      properties:
        generation: {type: integer, description: "moves on every commit that changed the store; pass it back as since"}
        changed: {type: boolean, description: "false: the wait ran out with nothing new"}
        campaigns: {type: array, items: {$ref: "#/components/schemas/Campaign"}, description: "the newest 100"}
        running: {type: integer, description: "engine runs now running"}
    SubmitReply:
      type: object
      properties:
        campaign: {$ref: "#/components/schemas/Campaign"}
        jobs_new: {type: integer, description: "jobs created, or requeued after a cancel or failure"}
        jobs_reused: {type: integer, description: "points that already had a job (same key): not run again"}
        replayed: {type: boolean}
    ResultRow:
      type: object
      properties:
        job_id: {type: integer}
        key: {type: string}
        parameters: {type: object}
        impactor.diameter: {type: number}
        impactor.edge_distance: {type: number}
        impactor.velocity: {type: number}
        mesh.fine_spacing: {type: number}
        result: {type: object}
security:
  - {}
  - bearer: []
paths:
  /health:
    get:
      summary: Liveness; open without a token.
      responses:
        "200": {description: ok, content: {application/json: {schema: {type: object, properties: {status: {const: ok}, engine_version: {type: string}, uptime_seconds: {type: number}, running: {type: integer}}}}}}
        "400": {$ref: "#/components/responses/Error"}
        "405": {$ref: "#/components/responses/Error"}
        "500": {$ref: "#/components/responses/Error"}
        "503": {$ref: "#/components/responses/Error"}
  /metrics:
    get:
      summary: Prometheus text exposition (jobs by state, attempts by outcome, HTTP responses by code).
      responses:
        "200": {description: metrics, content: {text/plain: {schema: {type: string}}}}
        "400": {$ref: "#/components/responses/Error"}
        "401": {$ref: "#/components/responses/Error"}
        "405": {$ref: "#/components/responses/Error"}
        "500": {$ref: "#/components/responses/Error"}
  /api/v1/campaigns:
    post:
      summary: Submit a campaign (schemas/campaign.schema.json).
      parameters:
        - name: Idempotency-Key
          in: header
          description: A replay with the same key and body returns the first campaign (200); the same key with another body is 409.
          description: 1 to 200 visible ASCII characters; a replay is recognised by the parsed JSON, so whitespace and key order do not matter.
          schema: {type: string, minLength: 1, maxLength: 200, pattern: "^[!-~]+$"}
        - name: dry_run
          in: query
          description: "true: check and expand the campaign and answer 200 with the jobs it would queue (DryRunReply); nothing is stored"
          schema: {type: string, enum: ["true", "false"], default: "false"}
      requestBody:
        required: true
        content:
          application/json:
            schema: {$ref: "campaign.schema.json"}
      responses:
        "201": {description: created, content: {application/json: {schema: {$ref: "#/components/schemas/SubmitReply"}}}}
        "200":
          description: an Idempotency-Key replay (SubmitReply), or a dry run's plan (DryRunReply)
          content:
            application/json:
              schema: {oneOf: [{$ref: "#/components/schemas/SubmitReply"}, {$ref: "#/components/schemas/DryRunReply"}]}
        "400": {$ref: "#/components/responses/Error"}
        "409": {$ref: "#/components/responses/Error"}
        "413": {$ref: "#/components/responses/Error"}
        "422": {$ref: "#/components/responses/Error"}
        "401": {$ref: "#/components/responses/Error"}
        "405": {$ref: "#/components/responses/Error"}
        "500": {$ref: "#/components/responses/Error"}
    get:
      summary: Campaigns, newest first.
      parameters:
        - {name: limit, in: query, schema: {type: integer, minimum: 1, maximum: 1000, default: 100}}
        - {name: offset, in: query, schema: {type: integer, minimum: 0, maximum: 2147483647, default: 0}}
      responses:
        "200":
          description: a page
          content:
            application/json:
              schema: {type: object, properties: {campaigns: {type: array, items: {$ref: "#/components/schemas/Campaign"}}, next_offset: {type: [integer, "null"]}}}
        "400": {$ref: "#/components/responses/Error"}
        "401": {$ref: "#/components/responses/Error"}
        "405": {$ref: "#/components/responses/Error"}
        "500": {$ref: "#/components/responses/Error"}
  /:
    get:
      summary: "The dashboard (service/web/, served from the daemon's binary; its scripts, styles and Chart.js are under /assets/). No token needed: it holds no data."
      security: []
      responses:
        "200": {description: the page, content: {text/html: {}}}
        "304": {description: "If-None-Match named its ETag"}
  /assets/{path}:
    get:
      summary: "The dashboard's scripts, styles, data and Debian's Chart.js (vendor/chart.min.js), as embedded in the daemon. No token needed."
      security: []
      parameters: [{name: path, in: path, required: true, schema: {type: string, pattern: "^[A-Za-z0-9._/-]{1,200}$"}}]
      responses:
        "200": {description: the file}
        "304": {description: "If-None-Match named its ETag"}
        "404": {$ref: "#/components/responses/Error"}
  /api/v1/events:
    get:
      summary: "A watch: held until the store changes after generation `since`, or `wait` seconds pass; then the campaigns' summaries (the dashboard's live updates)."
      parameters:
        - {name: since, in: query, schema: {type: integer, minimum: 0, default: 0}, description: "the generation last seen; 0 answers at once"}
        - {name: wait, in: query, schema: {type: integer, minimum: 0, maximum: 50, default: 20}, description: "s to hold the request"}
      responses:
        "200": {description: the state now, content: {application/json: {schema: {$ref: "#/components/schemas/Events"}}}}
        "400": {$ref: "#/components/responses/Error"}
        "401": {$ref: "#/components/responses/Error"}
        "405": {$ref: "#/components/responses/Error"}
        "500": {$ref: "#/components/responses/Error"}
  /api/v1/campaigns/{id}:
    get:
      parameters: [{$ref: "#/components/parameters/Id"}]
      responses:
        "200": {description: the campaign, content: {application/json: {schema: {$ref: "#/components/schemas/Campaign"}}}}
        "404": {$ref: "#/components/responses/Error"}
        "400": {$ref: "#/components/responses/Error"}
        "401": {$ref: "#/components/responses/Error"}
        "405": {$ref: "#/components/responses/Error"}
        "500": {$ref: "#/components/responses/Error"}
  /api/v1/campaigns/{id}/cancel:
    post:
      summary: Cancel every unfinished job of the campaign (idempotent; a job shared with another campaign is canceled there too).
      parameters: [{$ref: "#/components/parameters/Id"}]
      responses:
        "200": {description: the campaign after the request, content: {application/json: {schema: {$ref: "#/components/schemas/Campaign"}}}}
        "404": {$ref: "#/components/responses/Error"}
        "400": {$ref: "#/components/responses/Error"}
        "401": {$ref: "#/components/responses/Error"}
        "405": {$ref: "#/components/responses/Error"}
        "500": {$ref: "#/components/responses/Error"}
  /api/v1/jobs:
    get:
      summary: Jobs in id order, keyset pagination.
      parameters:
        - $ref: "#/components/parameters/Filter"
        - $ref: "#/components/parameters/State"
        - $ref: "#/components/parameters/Campaign"
        - {name: limit, in: query, schema: {type: integer, minimum: 1, maximum: 1000, default: 100}}
        - {name: after, in: query, description: "ids greater than this", schema: {type: integer, minimum: 0, maximum: 999999999999999999, default: 0}}
      responses:
        "200":
          description: a page
          content:
            application/json:
              schema: {type: object, properties: {jobs: {type: array, items: {$ref: "#/components/schemas/Job"}}, next_after: {type: [integer, "null"]}}}
        "400": {$ref: "#/components/responses/Error"}
        "401": {$ref: "#/components/responses/Error"}
        "405": {$ref: "#/components/responses/Error"}
        "500": {$ref: "#/components/responses/Error"}
  /api/v1/jobs/{id}:
    get:
      parameters: [{$ref: "#/components/parameters/Id"}]
      responses:
        "200": {description: the job, content: {application/json: {schema: {$ref: "#/components/schemas/JobDetail"}}}}
        "404": {$ref: "#/components/responses/Error"}
        "400": {$ref: "#/components/responses/Error"}
        "401": {$ref: "#/components/responses/Error"}
        "405": {$ref: "#/components/responses/Error"}
        "500": {$ref: "#/components/responses/Error"}
  /api/v1/jobs/{id}/cancel:
    post:
      summary: QUEUED becomes CANCELED; INITIALIZING or RUNNING becomes CANCELING (SIGTERM, SIGKILL after the grace period) then CANCELED; other states stay.
      parameters: [{$ref: "#/components/parameters/Id"}]
      responses:
        "200": {description: the state after the request, content: {application/json: {schema: {type: object, properties: {id: {type: integer}, state: {$ref: "#/components/schemas/JobState"}}}}}}
        "404": {$ref: "#/components/responses/Error"}
        "400": {$ref: "#/components/responses/Error"}
        "401": {$ref: "#/components/responses/Error"}
        "405": {$ref: "#/components/responses/Error"}
        "500": {$ref: "#/components/responses/Error"}
  /api/v1/jobs/{id}/artifacts:
    get:
      summary: Files of the attempt that produced the result (else the newest attempt), listed by the server.
      parameters: [{$ref: "#/components/parameters/Id"}]
      responses:
        "200":
          description: the list
          content:
            application/json:
              schema:
                type: object
                properties:
                  job: {type: integer}
                  artifacts: {type: array, items: {type: object, properties: {name: {type: string}, size: {type: integer}, content_type: {type: string}, url: {type: string}}}}
        "404": {$ref: "#/components/responses/Error"}
        "400": {$ref: "#/components/responses/Error"}
        "401": {$ref: "#/components/responses/Error"}
        "405": {$ref: "#/components/responses/Error"}
        "500": {$ref: "#/components/responses/Error"}
  /api/v1/jobs/{id}/artifacts/{name}:
    get:
      summary: One listed artifact; `name` must equal a listed name exactly (result.json, force.csv, cracks.xdmf, pictures/*.png, ...).
      parameters:
        - $ref: "#/components/parameters/Id"
        - {name: name, in: path, required: true, schema: {type: string}}
        - {name: Range, in: header, description: "one byte range (bytes=A-B, bytes=A-, bytes=-N); several ranges or another unit are ignored (the whole file)", schema: {type: string}}
      responses:
        "200": {description: the file}
        "206": {description: "the range, with Content-Range: bytes A-B/SIZE"}
        "404": {$ref: "#/components/responses/Error"}
        "400": {$ref: "#/components/responses/Error"}
        "401": {$ref: "#/components/responses/Error"}
        "405": {$ref: "#/components/responses/Error"}
        "416": {$ref: "#/components/responses/Error"}
        "500": {$ref: "#/components/responses/Error"}
  /api/v1/results:
    get:
      summary: Completed jobs' parameters and results.
      parameters:
        - $ref: "#/components/parameters/Filter"
        - $ref: "#/components/parameters/State"
        - $ref: "#/components/parameters/Campaign"
        - {name: format, in: query, schema: {type: string, enum: [json, csv], default: json}}
        - {name: limit, in: query, schema: {type: integer, minimum: 1, maximum: 100000, default: 10000}}
      responses:
        "200":
          description: the rows
          content:
            application/json:
              schema: {type: object, properties: {results: {type: array, items: {$ref: "#/components/schemas/ResultRow"}}, count: {type: integer}}}
            text/csv:
              schema: {type: string, description: "job_id,key,impactor.diameter,impactor.edge_distance,impactor.velocity,mesh.fine_spacing,result.nodes,result.steps,result.peak_force,result.hertz_peak_force,result.contact_time,result.broken_facets,result.crack_area,result.morphology.class,result.wall_time,result.state_hash"}
        "400": {$ref: "#/components/responses/Error"}
        "401": {$ref: "#/components/responses/Error"}
        "405": {$ref: "#/components/responses/Error"}
        "500": {$ref: "#/components/responses/Error"}
