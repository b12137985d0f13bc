# gaitopt's HTTP API (gaitoptd, server/http_api.hpp) and its JSON types: the job
# (api/gait_job.hpp, parsed by parseJob), the result (api/result_json.hpp, written by
# writeResultJson) that `gaitopt solve` also reads and writes, and the service's resources.
# SI units and radians throughout; world x forward, z up, y to the left. Served by gaitoptd at
# /v1/openapi.yaml; tests/service checks real responses against it. Each operationId is the
# name of its handler in server/http_*.cpp.
openapi: 3.1.0
info:
  title: gaitopt
  version: 0.1.0
  license:
    name: MIT
    identifier: MIT
  description: >
    Minimum-energy periodic running gaits for bipeds on a planar or a free (3D) floating base,
    by the method of Fujimoto (2007),
    Minimum Energy Trajectory Planning for Biped Robots. Every error has the one shape of the
    Error schema. A method that a path below does not list is answered with 405
    (method_not_allowed) and an Allow header naming the methods it lists; a path not below
    with 404 (not_found). Every answer carries X-Request-Id (the client's own when it sent a
    token of at most 128 letters, digits and -_.:, else one the server made); a 500
    (internal_error) is a bug in gaitoptd, logged with that id. Any operation may also be
    answered, before its request is read, 503 too_many_connections with Retry-After when the
    server has --max-connections open, and 408 request_timeout when the request (line,
    headers and body) has not arrived within --request-timeout of its first byte. Any
    operation may be answered 503 store_unavailable with Retry-After while the job store
    cannot be read or written (a full disk, a read-only file, an I/O error): nothing was
    changed, and the same request succeeds once the store is back.
    Numbers beyond a double (1e400) are invalid_job naming their field; a key given twice in
    one object, nesting deeper than 32 levels and strings that are not UTF-8 are invalid_json
    naming where they are. The ranges below (stride, period, tolerances, limits) are the
    plausible ones: a value outside is refused before any solver sees it.
servers:
  - url: http://127.0.0.1:8080
    description: gaitoptd on its defaults (`make run`)
security:
  - {}
  - bearer: []
tags:
  - name: service
    description: Liveness, metrics and this document
  - name: jobs
    description: Gait optimisation jobs, their results and figures
  - name: models
    description: The bundled models
  - name: web
    description: The web page, a client of this API in the browser
paths:
  /healthz:
    get:
      operationId: getHealth
      tags: [service]
      summary: Liveness; never needs the token
      security: [{}]
      responses:
        '200':
          description: The server answers.
          content:
            application/json:
              schema:
                type: object
                required: [status]
                properties:
                  status: {const: ok}
  /metrics:
    get:
      operationId: getMetrics
      tags: [service]
      summary: Prometheus text format (version 0.0.4)
      description: >
        gaitopt_queue_depth, gaitopt_queue_capacity, gaitopt_jobs_running, gaitopt_workers
        (gauges); gaitopt_jobs_finished_total{status}, gaitopt_http_requests_total{code}
        (counters since start); gaitopt_solve_seconds (histogram of solve wall times).
      responses:
        '200':
          description: The metrics.
          content:
            text/plain:
              schema: {type: string}
        '401': {$ref: '#/components/responses/Unauthorized'}
  /v1/openapi.yaml:
    get:
      operationId: getOpenApi
      tags: [service]
      summary: This document, as the server was built with it
      responses:
        '200':
          description: OpenAPI 3.1 YAML.
          content:
            application/yaml:
              schema: {type: string}
        '401': {$ref: '#/components/responses/Unauthorized'}
  /v1/jobs:
    post:
      operationId: submitJob
      tags: [jobs]
      summary: Submit a job
      description: >
        The body is validated completely (as `gaitopt check` does) before anything is stored;
        a 202 means the job is durably stored and queued. The job's solver.max_iterations and
        solver.max_time_seconds are capped by the server's --max-iterations and --max-time.
      parameters:
        - name: Idempotency-Key
          in: header
          required: false
          description: >
            At most 200 characters. A retried submission with the same key and the same JSON
            value as body returns the same job (202, header Idempotent-Replayed: true); the
            same key with a different body is a 409.
          schema: {type: string, maxLength: 200}
      requestBody:
        required: true
        content:
          application/json:
            schema: {$ref: '#/components/schemas/Job'}
      responses:
        '202':
          description: Accepted and queued; Location names the job.
          headers:
            Location:
              schema: {type: string}
              description: /v1/jobs/{id}
            Idempotent-Replayed:
              schema: {const: 'true'}
              description: Present when the Idempotency-Key found the job of an earlier submission.
          content:
            application/json:
              schema: {$ref: '#/components/schemas/JobResource'}
        '400':
          $ref: '#/components/responses/Error'
          description: >
            A rejected job: invalid_json, invalid_job, invalid_model or unknown_model, with
            `field` its JSON path; invalid_header for an Idempotency-Key over 200 characters;
            bad_request for a body that cannot be read.
        '401': {$ref: '#/components/responses/Unauthorized'}
        '409':
          $ref: '#/components/responses/Error'
          description: idempotency_key_reused, the key was sent before with another body.
        '413':
          $ref: '#/components/responses/Error'
          description: body_too_large, the body is over the server's --max-body.
        '415':
          $ref: '#/components/responses/Error'
          description: unsupported_media_type, the Content-Type is not application/json.
        '503': {$ref: '#/components/responses/QueueFull'}
    get:
      operationId: listJobs
      tags: [jobs]
      summary: List jobs, newest first
      parameters:
        - {name: status, in: query, schema: {$ref: '#/components/schemas/JobStatus'}}
        - {name: limit, in: query, schema: {type: integer, minimum: 1, maximum: 100, default: 20}}
        - name: cursor
          in: query
          description: The next_cursor of the previous page.
          schema: {type: string}
      responses:
        '200':
          description: One page.
          content:
            application/json:
              schema: {$ref: '#/components/schemas/JobList'}
        '400':
          $ref: '#/components/responses/Error'
          description: >
            invalid_query, `field` naming the parameter: a status, limit or cursor out of its
            range, or an unknown parameter.
        '401': {$ref: '#/components/responses/Unauthorized'}
  /v1/jobs/{id}:
    parameters:
      - {name: id, in: path, required: true, schema: {type: string}}
    get:
      operationId: getJob
      tags: [jobs]
      summary: A job, its history and (while running) its live progress
      responses:
        '200':
          description: The job.
          content:
            application/json:
              schema: {$ref: '#/components/schemas/JobDetail'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '404':
          $ref: '#/components/responses/Error'
          description: not_found, no such job.
    delete:
      operationId: cancelJob
      tags: [jobs]
      summary: Cancel a job
      description: >
        A queued job is cancelled at once (200). A running job's solver is told to stop and
        stops within about a second (202; the job then becomes cancelled). A finished job
        cannot be cancelled (409).
      responses:
        '200':
          description: It was queued and is cancelled.
          content:
            application/json:
              schema: {$ref: '#/components/schemas/JobResource'}
        '202':
          description: It is running and stops within about a second.
          content:
            application/json:
              schema: {$ref: '#/components/schemas/JobResource'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '404':
          $ref: '#/components/responses/Error'
          description: not_found, no such job.
        '409':
          $ref: '#/components/responses/Error'
          description: already_finished, the job has succeeded, failed or been cancelled.
        '413':
          $ref: '#/components/responses/Error'
          description: >
            body_too_large: the operation takes no body, but one over the server's --max-body
            is still read and refused.
  /v1/jobs/{id}/result:
    parameters:
      - {name: id, in: path, required: true, schema: {type: string}}
      - {name: format, in: query, schema: {enum: [json, csv], default: json}}
    get:
      operationId: getJobResult
      tags: [jobs]
      summary: The result of a finished job
      description: >
        Succeeded jobs have one; failed jobs have the last iterate's when the solver stopped at
        a limit with a step that can be sampled (its convergence.converged is false). 409 while
        queued or running; 404 (no_result) for a finished job without one.
        ?format=csv gives the trajectory table (api/result_csv.hpp).
      responses:
        '200':
          description: The result.
          content:
            application/json:
              schema: {$ref: '#/components/schemas/Result'}
            text/csv:
              schema: {type: string}
        '400':
          $ref: '#/components/responses/Error'
          description: invalid_query, a format other than json or csv.
        '401': {$ref: '#/components/responses/Unauthorized'}
        '404':
          $ref: '#/components/responses/Error'
          description: not_found, no such job; no_result, the job finished without a result.
        '409':
          $ref: '#/components/responses/Error'
          description: not_finished, the job is queued or running.
  /v1/jobs/{id}/poses:
    parameters:
      - {name: id, in: path, required: true, schema: {type: string}}
    get:
      operationId: getJobPoses
      tags: [jobs]
      summary: The result's stick figure, for animation
      description: >
        For every sample of the result's trajectory, the world position of each moving URDF
        body's origin and centre of mass and of the two feet, by forward kinematics on the
        job's model (api/step_poses.hpp). Available whenever the result is.
      responses:
        '200':
          description: The poses.
          content:
            application/json:
              schema: {$ref: '#/components/schemas/Poses'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '404':
          $ref: '#/components/responses/Error'
          description: not_found, no such job; no_result, the job finished without a result.
        '409':
          $ref: '#/components/responses/Error'
          description: not_finished, the job is queued or running.
  /v1/jobs/{id}/plots/{name}.svg:
    parameters:
      - {name: id, in: path, required: true, schema: {type: string}}
      - name: name
        in: path
        required: true
        schema:
          enum: [joint_angles, joint_velocities, joint_torques, joint_powers, ground_force,
                 base_motion, snapshots]
    get:
      operationId: getJobPlot
      tags: [jobs]
      summary: A figure of the result, as `gaitopt solve --plots` draws it
      responses:
        '200':
          description: SVG.
          content:
            image/svg+xml:
              schema: {type: string}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '404':
          $ref: '#/components/responses/Error'
          description: not_found, no such job, or the job has no such figure (no result).
  /v1/models:
    get:
      operationId: listModels
      tags: [models]
      summary: The bundled models
      responses:
        '200':
          description: Their names.
          content:
            application/json:
              schema:
                type: object
                required: [models]
                properties:
                  models:
                    type: array
                    items:
                      type: object
                      required: [name, description, links]
                      properties:
                        name: {type: string}
                        description: {type: string}
                        links:
                          type: object
                          required: [self]
                          properties:
                            self: {type: string}
        '401': {$ref: '#/components/responses/Unauthorized'}
  /v1/models/{name}:
    parameters:
      - {name: name, in: path, required: true, schema: {type: string}}
    get:
      operationId: getModel
      tags: [models]
      summary: A bundled model's coordinates, contacts and mirror map
      responses:
        '200':
          description: The model.
          content:
            application/json:
              schema: {$ref: '#/components/schemas/ModelDescription'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '404':
          $ref: '#/components/responses/Error'
          description: not_found, no bundled model of that name.
  /:
    get:
      operationId: getWebApp
      tags: [web]
      summary: The web page (server/web/), without the token
      description: >
        Submit, follow and watch jobs in a browser; it calls only this API, with the bearer
        token it asks for. Served with Content-Security-Policy default-src 'self' (no inline
        script, nothing from another host) and X-Content-Type-Options nosniff.
      security: [{}]
      responses:
        '200':
          description: The page.
          content:
            text/html:
              schema: {type: string}
  /web/{file}:
    parameters:
      - {name: file, in: path, required: true, schema: {type: string}}
    get:
      operationId: getWebAsset
      tags: [web]
      summary: A file of the web page (script, style sheet, icon), without the token
      security: [{}]
      responses:
        '200':
          description: The file, with the page's security headers.
          content:
            text/html:
              schema: {type: string}
            text/javascript:
              schema: {type: string}
            text/css:
              schema: {type: string}
            image/svg+xml:
              schema: {type: string}
        '404':
          $ref: '#/components/responses/Error'
          description: not_found, the page has no such file.
components:
  securitySchemes:
    bearer:
      type: http
      scheme: bearer
      description: Required on every route but /healthz when gaitoptd runs with --auth-token-file.
  responses:
    Error:
      description: An error, in the one shape of every error.
      content:
        application/json:
          schema: {$ref: '#/components/schemas/Error'}
    Unauthorized:
      description: >
        unauthorized: the server runs with --auth-token-file and the request has no valid
        Authorization: Bearer token.
      headers:
        WWW-Authenticate:
          schema: {type: string}
          description: Bearer realm="gaitoptd"
      content:
        application/json:
          schema: {$ref: '#/components/schemas/Error'}
    QueueFull:
      description: queue_full, the job queue is at its --queue-size; nothing was stored.
      headers:
        Retry-After:
          schema: {type: integer}
          description: Seconds to wait before submitting again.
      content:
        application/json:
          schema: {$ref: '#/components/schemas/Error'}
  schemas:
    JobStatus:
      enum: [queued, running, succeeded, failed, cancelled]
    Timestamp:
      description: RFC 3339, UTC, milliseconds; null while it has not happened.
      oneOf:
        - {type: string, pattern: '^\d{4}-\d\d-\d\dT\d\d:\d\d:\d\d\.\d{3}Z$'}
        - {type: 'null'}
    JobResource:
      type: object
      required: [id, status, summary, created_at, started_at, finished_at, attempts,
                 cancel_requested, progress, termination, error, links]
      properties:
        id: {type: string, pattern: '^j[0-9a-f]{16}$'}
        status: {$ref: '#/components/schemas/JobStatus'}
        summary:
          description: >
            What the job solves, read off its spec with the job's defaults filled in, for
            tables of jobs.
          type: object
          required: [model, stride, period, stance, cost, support_ratio]
          properties:
            model:
              description: the bundled model's name, or an inline model's `name` (null when it gives none)
              type: [string, 'null']
            stride: {type: number}
            period: {type: number}
            stance: {type: string, enum: [left, right]}
            cost: {type: string, enum: [net_work, positive_work, torque_squared]}
            support_ratio:
              description: the held support ratio; null when it is optimised
              type: [number, 'null']
        created_at: {$ref: '#/components/schemas/Timestamp'}
        started_at:
          description: Start of the current (or last) run.
          $ref: '#/components/schemas/Timestamp'
        finished_at: {$ref: '#/components/schemas/Timestamp'}
        attempts:
          description: >
            Runs started; a job that was running when its server died runs again (on any
            server sharing the database), up to the server's --max-attempts runs.
          type: integer
          minimum: 0
        server:
          description: >
            The id of the server that runs (or ran) the latest attempt (gaitoptd --server-id);
            null before the first run.
          type: [string, 'null']
        cancel_requested: {type: boolean}
        progress:
          description: >
            While running: the solver's last iteration (iteration is null while the initial
            guess is being made periodic) and the wall time since the run started [s].
          oneOf:
            - type: 'null'
            - type: object
              required: [elapsed_seconds, iteration]
              properties:
                elapsed_seconds: {type: number, minimum: 0}
                iteration: {type: [integer, 'null']}
                energy_J: {type: number}
                objective: {type: number}
                gradient_norm: {type: number, minimum: 0}
                continuity_residual: {type: number, minimum: 0}
        termination:
          description: The solver's termination of the finished run.
          oneOf:
            - type: 'null'
            - enum: [converged, iteration_limit, time_limit, cancelled, diverged, stalled]
        error:
          description: Why a job failed or was cancelled.
          oneOf:
            - type: 'null'
            - type: object
              required: [code, message]
              properties:
                code: {type: string}
                message: {type: string}
        links:
          type: object
          required: [self]
          properties:
            self: {type: string}
            result: {type: string}
            poses: {type: string}
            plots:
              type: array
              items: {type: string}
    JobDetail:
      allOf:
        - $ref: '#/components/schemas/JobResource'
        - type: object
          required: [spec, history]
          properties:
            spec: {$ref: '#/components/schemas/Job'}
            history:
              type: array
              items:
                type: object
                required: [status, at, reason]
                properties:
                  status: {$ref: '#/components/schemas/JobStatus'}
                  at: {$ref: '#/components/schemas/Timestamp'}
                  reason: {type: string}
    JobList:
      type: object
      required: [jobs, next_cursor]
      properties:
        jobs:
          type: array
          items: {$ref: '#/components/schemas/JobResource'}
        next_cursor: {type: [string, 'null']}
    ModelDescription:
      type: object
      required: [name, description, base, bases, base_link, mass_kg, coordinates, actuated,
                 contacts, mirror, mirror_negate, gravity]
      properties:
        name: {type: string}
        description: {type: string}
        base: {type: string, enum: [planar, free], description: the default base}
        bases:
          description: every base the model runs on, the default first
          type: array
          items: {type: string, enum: [planar, free]}
        base_link: {type: string}
        mass_kg: {type: number, exclusiveMinimum: 0}
        coordinates:
          description: >
            Names of q on the default base, actuated joints first, then base_pitch, base_x,
            base_z (planar) or base_yaw, base_pitch, base_roll, base_x, base_y, base_z (free).
          type: array
          items: {type: string}
        actuated:
          type: array
          items: {type: string}
        contacts:
          type: object
          required: [left, right]
          properties:
            left: {$ref: '#/components/schemas/Contact'}
            right: {$ref: '#/components/schemas/Contact'}
        mirror:
          type: array
          items:
            type: array
            items: {type: string}
            minItems: 2
            maxItems: 2
        mirror_negate:
          description: joints the left/right reflection negates (after the swap)
          type: array
          items: {type: string}
        gravity: {$ref: '#/components/schemas/Vector3'}
    Error:
      description: >
        Every error of the API. For a rejected job, `field` is the JSON path of the offending value ("gait.stride",
        "model.contacts.left.link", "model.mirror[1][0]", "solver.nodes"; "model" for a model
        without a floating base; empty for a body that is not JSON), and `message` starts with
        it ("gait.stride: must be in (0, 10] [m]").
      type: object
      required: [error]
      properties:
        error:
          type: object
          required: [code, message, field]
          properties:
            code:
              type: string
              description: >
                invalid_json, invalid_job, invalid_model, unknown_model (400, a rejected job);
                invalid_query, invalid_header, bad_request (400); unauthorized (401);
                not_found, no_result (404); method_not_allowed (405); idempotency_key_reused,
                not_finished, already_finished (409); body_too_large (413);
                request_timeout (408); unsupported_media_type (415); internal_error (500);
                queue_full, too_many_connections, store_unavailable (503).
              enum: [invalid_json, invalid_job, invalid_model, unknown_model, invalid_query,
                     invalid_header, bad_request, unauthorized, not_found, no_result,
                     method_not_allowed, idempotency_key_reused, not_finished,
                     already_finished, body_too_large, unsupported_media_type,
                     internal_error, queue_full, http_error, request_timeout,
                     too_many_connections, store_unavailable]
            message: {type: string}
            field: {type: string}

    Job:
      description: >
        One running step to solve. Every key outside this schema is an error (the message
        names it and the nearest known key). Only `model` and `gait` are required.
      type: object
      additionalProperties: false
      required: [model, gait]
      properties:
        model:
          oneOf:
            - $ref: '#/components/schemas/BundledModel'
            - $ref: '#/components/schemas/InlineModel'
        gait:
          type: object
          additionalProperties: false
          required: [stride, period]
          properties:
            stride: {type: number, exclusiveMinimum: 0, maximum: 10, description: 'S [m]: the landing foot touches down at (S, 0) (planar) or (S, lateral_offset, 0) (free)'}
            lateral_offset:
              type: number
              description: >
                Free base only: y of the landing point [m], finite, within the leg's length of
                the stance foot and on the landing foot's own side. Default: the lateral distance
                of the two feet with every coordinate zero (straight running along x).
            period: {type: number, minimum: 0.01, maximum: 10, description: 'T [s]: one step, landing to landing'}
            stance: {type: string, enum: [left, right], default: left, description: the support foot of the step}
            support_ratio:
              type: number
              exclusiveMinimum: 0
              exclusiveMaximum: 1
              description: >
                alpha, take-off at t = alpha T: when given, held at this value (a prescribed duty
                factor) instead of optimised; the default initial guess and any warm start
                start there.
        cost:
          type: object
          additionalProperties: false
          properties:
            type:
              type: string
              enum: [net_work, positive_work, torque_squared]
              default: net_work
              description: >
                net_work: the integral of the joint powers, regeneration counted (eq. 9) [J];
                positive_work: of their positive parts, smoothed [J]; torque_squared: of |tau|^2
                [N^2 m^2 s].
            smoothing_W:
              type: number
              exclusiveMinimum: 0
              maximum: 1.0e+6
              default: 1.0
              description: 'positive_work only: max(0, P) is replaced by (P + sqrt(P^2 + s^2)) / 2 [W]'
        solver:
          $ref: '#/components/schemas/SolverOptions'
        constraints:
          $ref: '#/components/schemas/Constraints'
        samples:
          type: integer
          minimum: 200
          maximum: 20000
          default: 500
          description: samples of the result's trajectory over [0, T] (at least 100 per phase)
        initial_guess:
          oneOf:
            - $ref: '#/components/schemas/Solution'
            - type: object
              additionalProperties: false
              required: [support_ratio]
              properties:
                support_ratio:
                  type: number
                  exclusiveMinimum: 0
                  exclusiveMaximum: 1
                  default: 0.7
                  description: the support ratio alpha of the default initial guess
          description: >
            a previous result's `solution` (a warm start: the gradient test is then measured on
            the default guess's scale, so a start at an optimum stops at once and a neighbouring
            gait takes a few iterations), or the default guess's alpha

    BundledModel:
      type: object
      additionalProperties: false
      required: [bundled]
      properties:
        bundled:
          type: string
          description: >
            A model of models/catalog.json (GET /v1/models); its URDF, feet and mirror map
            come from the catalog, so no other key but `base` is allowed.
        base:
          type: string
          enum: [planar, free]
          description: one of the bases the catalog lists for the model (default its first)

    InlineModel:
      description: >
        A robot given as URDF text. The root link becomes the base link on a planar floating
        base (base_pitch, base_x, base_z) or a free one (base_yaw, base_pitch, base_roll,
        base_x, base_y, base_z; ZYX Euler angles); every revolute, continuous and prismatic
        joint is actuated. A root link named 'world' (a fixed-base URDF) is rejected. A
        result's `model` object is a valid InlineModel.
      type: object
      additionalProperties: false
      required: [urdf, contacts, mirror]
      properties:
        urdf: {type: string, description: the URDF XML text}
        base: {type: string, enum: [planar, free], default: planar}
        base_link: {type: string, description: 'optional check: the URDF root link'}
        name: {type: string, description: "optional check: the URDF robot's name"}
        coordinates:
          type: array
          items: {type: string}
          description: 'optional check: the names of q in order (see Result.model.coordinates)'
        actuated:
          type: array
          items: {type: string}
          description: 'optional check: the names of the actuated joints in order'
        gravity:
          $ref: '#/components/schemas/Vector3'
          description: '[m/s^2], default [0, 0, -9.81]; no y component on a planar base'
        contacts:
          type: object
          additionalProperties: false
          required: [left, right]
          properties:
            left: {$ref: '#/components/schemas/Contact'}
            right: {$ref: '#/components/schemas/Contact'}
        mirror:
          description: >
            The left/right mirror map K (eq. 11): [left joint, right joint] pairs of actuated
            joints, a one-to-one swap; a pair repeated in reverse is the same pair. It must map
            joint k (from the base) of the left foot's leg onto joint k of the right foot's
            leg; joints in no pair map to themselves. The map, with mirror_negate, must be a
            reflection of the model's dynamics through the x-z plane (checked at two
            configurations, to 1e-3 of the inertia matrix, the bias and the leg length).
          type: array
          items:
            type: array
            items: {type: string}
            minItems: 2
            maxItems: 2
        mirror_negate:
          description: >
            Actuated joints whose sign flips under the reflection, after the swap: joints whose
            axis both sides of the URDF give alike (e.g. both hip-roll axes along +x); both
            joints of a pair, or neither.
          type: array
          items: {type: string}

    Contact:
      description: a point foot fixed on a link
      type: object
      additionalProperties: false
      required: [link, point]
      properties:
        link: {type: string, description: a URDF link}
        point:
          $ref: '#/components/schemas/Vector3'
          description: "the point in the link's frame [m]"

    SolverOptions:
      description: GaitSolverOptions (core/solver/gait_solver.hpp); defaults as there
      type: object
      additionalProperties: false
      properties:
        nodes: {type: integer, minimum: 2, maximum: 400, default: 10, description: M control nodes per phase}
        minimizer: {type: string, enum: [lbfgs, cg], default: lbfgs}
        torque_weight: {type: number, minimum: 0, maximum: 1.0e+6, default: 1.0e-4, description: 'torque-squared regularisation [J/(N m)^2 per unit reflected time]'}
        control_scale: {type: number, minimum: 0, maximum: 1.0e+6, default: 0, description: 'joint-acceleration scale of the metric [rad/s^2]; 0: 4 / T^2'}
        continuity_tolerance: {type: number, exclusiveMinimum: 0, maximum: 1, default: 1.0e-6, description: 'on the take-off residual |c| (rad, m, rad/s, m/s)'}
        gradient_tolerance: {type: number, minimum: 0, maximum: 1, default: 1.0e-2, description: 'relative to the projected gradient at the restored start; for a warm start (initial_guess a solution) at the restored default guess, so that a start at an optimum stops at once'}
        function_tolerance: {type: number, minimum: 0, maximum: 1, default: 1.0e-5, description: relative change of the objective in one iteration}
        max_iterations: {type: integer, minimum: 1, maximum: 1000000, default: 1000}
        max_time_seconds: {type: number, exclusiveMinimum: 0, maximum: 1.0e+6, default: 600}
        max_corrections: {type: integer, minimum: 1, maximum: 100, default: 12}
        integration_tolerance: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1.0e-3, default: 1.0e-12}
        cost_tolerance: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1.0e-3, default: 1.0e-9, description: 'rtol = atol of the cost integrals (the objective, the net work) in the state integration, where looser than integration_tolerance'}
        adjoint_tolerance: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1.0e-3, default: 1.0e-8, description: 'rtol = atol of the gradient''s costate solves (which carry the take-off Jacobian''s columns at trial points)'}
        threads: {type: integer, minimum: 1, maximum: 2, default: 1, description: 'threads of the solve: 2 integrates the flight phase and the support phase''s last third on a second thread beside the rest of the support phase, the same result sooner where a core is free'}
        restoration:
          type: object
          additionalProperties: false
          properties:
            max_iterations: {type: integer, minimum: 0, maximum: 10000, default: 100}
            tolerance: {type: number, exclusiveMinimum: 0, maximum: 1, default: 1.0e-8}
            initial_damping: {type: number, exclusiveMinimum: 0, maximum: 1.0e+6, default: 1.0e-2}
            max_time_seconds: {type: number, exclusiveMinimum: 0, maximum: 1.0e+9, default: 1.0e+9, description: '[s]; 1e9: none but the solve''s own'}
            velocity_row_scale_s: {type: number, minimum: 0, maximum: 100, default: 0, description: '[s]; 0: T / 5'}

    Constraints:
      description: >
        Physical-validity conditions held as penalties (core/problem/physical_constraints.hpp);
        all off by default, as in the reference. friction_coefficient is also the bound of the
        result's friction check.
      type: object
      additionalProperties: false
      properties:
        normal_force: {type: boolean, default: false, description: 'the normal ground force >= 0 in support'}
        friction: {type: boolean, default: false, description: '|f_t| <= mu fz in support: |fx| planar, sqrt(fx^2 + fy^2) on a free base'}
        foot_clearance: {type: boolean, default: false, description: 'swing foot at or above the ground'}
        torque_limits: {type: boolean, default: false, description: '|tau| <= the URDF effort limits'}
        velocity_limits: {type: boolean, default: false, description: '|qd| <= the URDF velocity limits'}
        joint_limits: {type: boolean, default: false, description: 'lower <= theta <= upper, the URDF position limits'}
        friction_coefficient: {type: number, exclusiveMinimum: 0, maximum: 10, default: 1.0}
        weight: {type: number, exclusiveMinimum: 0, maximum: 1.0e+12, default: 1000, description: '[W], on the dimensionless squared violations'}
        margin: {type: number, minimum: 0, exclusiveMaximum: 1, default: 0, description: 'bounds tightened by this fraction (of a limit, of m g, of the leg length, of a joint range; not the flight foot heights)'}

    Vector3:
      type: array
      items: {type: number}
      minItems: 3
      maxItems: 3

    Solution:
      description: >
        The solver's iterate, to warm-start another job on the same model: z0p = (theta, phi)
        at t = 0 (ns = N + 1 entries planar, N + 3 free), the pre-landing velocities qd at t = T
        (nq), and the support ratio alpha; V, M rows (uniform nodes of the reflected time tau
        in [0, 1]) of 2N joint accelerations [rad/s^2]: the support phase's, then the flight
        phase's (the controls; the torques follow from the hybrid dynamics). V is resampled to
        solver.nodes when M differs.
      type: object
      additionalProperties: false
      required: [z0p, V]
      properties:
        nodes: {type: integer, minimum: 2, maximum: 400, description: 'M, the rows of V'}
        z0p: {type: array, items: {type: number}}
        V:
          type: array
          minItems: 2
          maxItems: 400
          items: {type: array, items: {type: number}}

    Poses:
      description: >
        A result's stick figure (api/step_poses.hpp): world positions [m, rounded to 1 um] per
        sample. Several steps in a row: step k + 1 is step k with left and right swapped and
        shifted forward by the stride; on a free base also reflected about the landing point
        (y -> lateral_offset - y).
      type: object
      required: [base, gait, bodies, feet, t, phase, origins, coms]
      properties:
        base: {type: string, enum: [planar, free]}
        gait:
          type: object
          required: [stride, period, support_ratio, stance, lateral_offset]
          properties:
            stride: {type: number}
            period: {type: number}
            support_ratio: {type: number}
            stance: {type: string, enum: [left, right]}
            lateral_offset: {type: number, description: 'y of the landing point [m]; 0 on a planar base'}
        bodies:
          description: the moving URDF bodies, the base link first, parents before children
          type: array
          items:
            type: object
            required: [link, joint, parent, leg]
            properties:
              link: {type: string}
              joint: {type: string}
              parent: {type: integer, minimum: -1, description: 'index into bodies; -1 for the base link'}
              leg: {type: string, enum: [left, right, ''], description: on the chain from the base to that foot}
        feet:
          type: object
          required: [left, right]
          properties:
            left: {$ref: '#/components/schemas/PosesFoot'}
            right: {$ref: '#/components/schemas/PosesFoot'}
        t: {type: array, items: {type: number}, description: "the result's sample times [s]"}
        phase: {type: array, items: {type: string, enum: [support, flight]}}
        origins:
          description: per sample, per body, the origin of its frame (its joint)
          type: array
          items: {type: array, items: {$ref: '#/components/schemas/Vector3'}}
        coms:
          description: per sample, per body, its centre of mass
          type: array
          items: {type: array, items: {$ref: '#/components/schemas/Vector3'}}

    PosesFoot:
      type: object
      required: [body, positions]
      properties:
        body: {type: integer, minimum: 0, description: 'the index into bodies of the body carrying the foot'}
        positions: {type: array, items: {$ref: '#/components/schemas/Vector3'}}

    JointMetrics:
      type: object
      required: [joint, peak_velocity, peak_torque, peak_power_positive, peak_power_negative, mean_power]
      properties:
        joint: {type: string}
        peak_velocity: {type: number, description: 'max |qd| [rad/s]'}
        peak_torque: {type: number, description: 'max |tau| [N m]'}
        peak_power_positive: {type: number, description: 'max(0, max power) [W]'}
        peak_power_negative: {type: number, description: 'min(0, min power) [W], <= 0'}
        mean_power: {type: number, description: '(1/T) integral of the power [W]'}

    Result:
      description: >
        One solved running step, t in [0, T] in real time. JSON numbers only, never NaN or
        infinity. Arrays indexed by sample hold one entry per sample, in order; per-sample
        vectors follow model.coordinates (q, qd, qdd) or model.actuated (tau, power).
      type: object
      required: [model, gait, trajectory, impact, metrics, validity, convergence, job, solution]
      properties:
        model:
          type: object
          required: [name, urdf, base, base_link, coordinates, actuated, contacts, mirror, gravity]
          properties:
            name: {type: string}
            urdf: {type: string, description: the URDF text used}
            base: {type: string, enum: [planar, free]}
            base_link: {type: string}
            coordinates:
              type: array
              items: {type: string}
              description: >
                names of q in order: every movable URDF joint (depth-first from the base link,
                siblings by name), then base_pitch, base_x, base_z (planar) or base_yaw,
                base_pitch, base_roll, base_x, base_y, base_z (free: R_WB = Rz(yaw) Ry(pitch)
                Rx(roll); qd holds the Euler-angle rates)
            actuated: {type: array, items: {type: string}}
            contacts:
              type: object
              properties:
                left: {$ref: '#/components/schemas/Contact'}
                right: {$ref: '#/components/schemas/Contact'}
            mirror:
              type: array
              items: {type: array, items: {type: string}, minItems: 2, maxItems: 2}
              description: a pure joint-name swap, each pair in both directions
            mirror_negate:
              type: array
              items: {type: string}
              description: 'joints the reflection negates, after the swap (free base, or when not empty)'
            gravity: {$ref: '#/components/schemas/Vector3'}
        gait:
          type: object
          properties:
            stride: {type: number, description: 'S [m]'}
            period: {type: number, description: 'T [s]'}
            support_ratio: {type: number, description: 'alpha: take-off at t = alpha T'}
            support_ratio_held: {type: boolean, description: 'true: the job held alpha (gait.support_ratio), false: optimised'}
            stance: {type: string, enum: [left, right]}
            lateral_offset: {type: number, description: 'free base: y of the landing point [m]'}
        trajectory:
          description: >
            Support samples from t = 0 (just after landing) to alpha T, then flight samples from
            alpha T to T (just before the next landing): the take-off instant appears twice. In
            support the stance foot is at the world origin and the base position follows from
            it; the landing foot touches (S, 0) (planar) or (S, lateral_offset, 0) (free) at
            t = T. World axes: x forward, y left, z up. The next step starts from the reflection
            of this one's end: joints swapped per mirror and negated per mirror_negate,
            base_x -> base_x - stride, base_y -> -(base_y - lateral_offset), base_yaw and
            base_roll negated; q(0) = Reflect(q(T)), qd(0) = Reflect(impact.post_qd).
          type: object
          properties:
            t: {type: array, items: {type: number}, description: '[s]'}
            phase: {type: array, items: {type: string, enum: [support, flight]}}
            q: {type: array, items: {type: array, items: {type: number}}, description: '[rad, m]'}
            qd: {type: array, items: {type: array, items: {type: number}}, description: '[rad/s, m/s]'}
            qdd: {type: array, items: {type: array, items: {type: number}}, description: '[rad/s^2, m/s^2], the dynamics at (q, qd, tau)'}
            tau: {type: array, items: {type: array, items: {type: number}}, description: '[N m]'}
            power: {type: array, items: {type: array, items: {type: number}}, description: 'qd_j tau_j [W]'}
            grf:
              type: array
              items:
                oneOf:
                  - {type: array, items: {type: number}, minItems: 2, maxItems: 3}
                  - {type: 'null'}
              description: '[fx, fz] (planar) or [fx, fy, fz] (free) [N] of the ground on the stance foot, world axes, so that H qdd + b = S^T tau + J_c^T grf; null in flight'
        impact:
          description: the perfectly inelastic landing at t = T, in this step's labels
          type: object
          properties:
            pre_qd: {type: array, items: {type: number}}
            post_qd: {type: array, items: {type: number}}
            impulse: {type: array, items: {type: number}, description: '[Fx, Fz] or [Fx, Fy, Fz] [N s] of the ground on the landing foot'}
            energy_loss_J: {type: number}
        metrics:
          type: object
          properties:
            energy_J: {type: number, description: 'E, the net actuator work of the step (eq. 9)'}
            mean_power_W: {type: number, description: 'E / T (Table 2: total consumption power)'}
            cost_of_transport: {type: number, description: 'E / (m g S)'}
            impact_loss_J: {type: number}
            abs_work_J: {type: number, description: 'the integral of the sum of |joint power|'}
            joints: {type: array, items: {$ref: '#/components/schemas/JointMetrics'}}
            left_right_mean:
              type: array
              items: {$ref: '#/components/schemas/JointMetrics'}
              description: "each joint's figures averaged with its mirror joint's (Table 2)"
        validity:
          type: object
          properties:
            ok: {type: boolean}
            checks:
              type: array
              items:
                type: object
                properties:
                  name: {type: string, description: 'e.g. min_normal_force_N; min_ checks hold when worst >= limit, max_ checks when worst <= limit'}
                  worst: {type: number}
                  t: {type: number, description: '[s] of the worst sample'}
                  limit: {type: number}
                  ok: {type: boolean}
                  detail: {type: string, description: the joint or foot concerned}
        convergence:
          description: the solver's summary (GaitSolverSummary)
          type: object
          properties:
            termination: {type: string, enum: [converged, iteration_limit, time_limit, cancelled, diverged, stalled]}
            converged: {type: boolean}
            message: {type: string}
            minimizer: {type: string, enum: [lbfgs, cg]}
            nodes: {type: integer}
            iterations: {type: integer}
            restoration_iterations: {type: integer}
            evaluations:
              type: object
              properties:
                function: {type: integer}
                gradient: {type: integer}
                residual: {type: integer}
                jacobian: {type: integer}
            energy_J: {type: number}
            objective: {type: number}
            initial_residual: {type: number}
            residual: {type: number, description: '|c| at the result: the continuity residual (rad, m, rad/s, m/s), the support phase''s two parts'' mismatch where they meet and the stance foot''s at take-off (docs/solver.md)'}
            initial_gradient_norm: {type: number}
            gradient_norm: {type: number}
            support_ratio: {type: number}
            histories:
              type: object
              properties:
                energy_J: {type: array, items: {type: number}}
                gradient_norm: {type: array, items: {type: number}}
                residual: {type: array, items: {type: number}}
            times:
              type: object
              properties:
                forward_seconds: {type: number}
                adjoint_seconds: {type: number}
                jacobian_seconds: {type: number}
                line_search_seconds: {type: number}
                restoration_seconds: {type: number}
                total_seconds: {type: number}
        job:
          description: the settings solved with, in the Job's format
          type: object
          properties:
            cost: {type: object}
            solver: {$ref: '#/components/schemas/SolverOptions'}
            constraints: {$ref: '#/components/schemas/Constraints'}
            samples: {type: integer}
        solution:
          $ref: '#/components/schemas/Solution'
