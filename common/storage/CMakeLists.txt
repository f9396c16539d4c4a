gtb_library(gtb_storage SOURCES blob_store.cc dir_lock.cc sql_head.cc sqlite.cc
  DEPS gtb_crypto gtb_base PkgConfig::SQLITE3)
add_subdirectory(sql)
