-- One row per completed model run × validation vessel: the vessel's windows in the run's fixed
-- validation sample and their summed ADE (m) at the run's horizon; what fct_verdict_choice compares.
create table if not exists run_validation_vessels (
    run_id varchar not null,
    mmsi bigint not null,
    windows bigint not null,
    ade_sum_m double not null,
    primary key (run_id, mmsi)
)
