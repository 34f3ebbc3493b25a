-- One row per epoch of a trained run: its losses, validation ADE, learning rate and seconds.
create table if not exists run_epochs (
    run_id varchar not null,
    epoch integer not null,
    train_data_loss double,
    train_physics_loss double,
    val_loss double,
    val_ade_m double,
    lr double,
    seconds double,
    primary key (run_id, epoch)
)
