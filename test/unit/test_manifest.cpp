#include <gtest/gtest.h>

#include "neurodyn/core/error.h"
#include "neurodyn/core/manifest.h"

using namespace neurodyn;

namespace {

const std::string kHeader = "split,image,label,x,y,angle\n";

std::string errorOf(const std::string& text) {
  try {
    parseManifest(text, "/data/set/m.csv");
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(Manifest, ParsesRowsResolvesPathsAndGroupsAlternatives) {
  const Manifest m = parseManifest(kHeader +
                                       "train,a.png,mug,64,64,0\n"
                                       "train,/abs/b.png,\"can, red\",10.5,20.25,-5\n"
                                       "\n"
                                       "test,pair.png,mug,30,40,10\r\n"
                                       "test,one.png,can,1,2,3\n"
                                       "test,pair.png,\"can, red\",90,40,-10\n",
                                   "/data/set/m.csv");
  ASSERT_EQ(m.rows.size(), 5u);
  EXPECT_EQ(m.rows[0].path, "/data/set/a.png");
  EXPECT_EQ(m.rows[1].path, "/abs/b.png");
  EXPECT_EQ(m.rows[1].label, "can, red");
  EXPECT_DOUBLE_EQ(m.rows[1].y, 20.25);
  EXPECT_EQ(m.rows[2].line, 5);
  EXPECT_EQ(m.train().size(), 2u);
  const auto tests = m.tests();
  ASSERT_EQ(tests.size(), 2u);
  EXPECT_EQ(tests[0].path, "/data/set/pair.png");
  ASSERT_EQ(tests[0].answers.size(), 2u);
  EXPECT_EQ(tests[0].answers[1].label, "can, red");
  EXPECT_EQ(tests[1].answers.size(), 1u);
}

TEST(Manifest, EveryKindOfBadManifestIsRefusedWithItsLine) {
  EXPECT_NE(errorOf("").find("empty manifest"), std::string::npos);
  EXPECT_NE(errorOf("image,split,label,x,y,angle\n").find("m.csv:1: the header"), std::string::npos);
  EXPECT_NE(errorOf(kHeader + "train,a.png,mug,1,2\n").find("m.csv:2: expected 6 fields, found 5"),
            std::string::npos);
  EXPECT_NE(errorOf(kHeader + "train,a.png,mug,1,2,0,7\n").find("found 7"), std::string::npos);
  EXPECT_NE(errorOf(kHeader + "validate,a.png,mug,1,2,0\n").find("unknown split 'validate'"),
            std::string::npos);
  EXPECT_NE(errorOf(kHeader + "test,a.png,mug,1,2,0\n").find("test row before any train row"),
            std::string::npos);
  EXPECT_NE(errorOf(kHeader + "train,a.png,mug,one,2,0\n").find("x 'one' is not a finite number"),
            std::string::npos);
  EXPECT_NE(errorOf(kHeader + "train,a.png,mug,1,nan,0\n").find("y 'nan'"), std::string::npos);
  EXPECT_NE(errorOf(kHeader + "train,a.png,mug,1,2,inf\n").find("angle"), std::string::npos);
  EXPECT_NE(errorOf(kHeader + "train,a.png,mug,1,2,\n").find("angle is empty"), std::string::npos);
  EXPECT_NE(errorOf(kHeader + "train,a.png,,1,2,0\n").find("label is empty"), std::string::npos);
  EXPECT_NE(errorOf(kHeader + "train,,mug,1,2,0\n").find("image is empty"), std::string::npos);
  EXPECT_NE(errorOf(kHeader + "train,\"a.png,mug,1,2,0\n").find("unterminated quote"), std::string::npos);
  EXPECT_NE(errorOf(kHeader + "train,a.png,mug,1,2,0\ntrain,a.png,mug,1,2x,0\n").find("m.csv:3:"),
            std::string::npos);
  EXPECT_THROW(readManifest("/nonexistent/m.csv"), Error);
}

TEST(Manifest, CsvFieldQuotesWhatNeedsIt) {
  EXPECT_EQ(csvField("plain"), "plain");
  EXPECT_EQ(csvField("a,b"), "\"a,b\"");
  EXPECT_EQ(csvField("say \"hi\""), "\"say \"\"hi\"\"\"");
  EXPECT_EQ(splitCsvLine(csvField("x,\"y\"")), std::vector<std::string>{"x,\"y\""});
}
