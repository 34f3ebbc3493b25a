-- One row per ingested input file: its bytes' hash, what it produced, and the archive files it
-- wrote.
create table if not exists ingest_manifest (
    input_path varchar not null,
    sha256 varchar not null primary key,
    source varchar not null,
    rows_read bigint not null,
    rows_written bigint not null,
    unparseable json not null,
    months varchar[] not null,
    files varchar[] not null,
    ingested_at timestamp not null,
    seconds double not null,
    unmapped_ship_types json not null default '{}',
    lossy_rows bigint not null default 0,
    file_bytes bigint[],
    file_sha256 varchar[]
)
