-- table: runs
-- only if column: order
-- Warehouses from before 2026-12 call the physics order `order`, an SQL keyword.
alter table runs rename column "order" to physics_order
