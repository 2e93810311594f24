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

TEST(Manifest, ScaleAndSymmetryColumnsAreOptionalWithDefaults) {
  const Manifest six = parseManifest(kHeader + "train,a.png,mug,1,2,0\n", "/d/m.csv");
  EXPECT_EQ(six.columns, 6);
  EXPECT_DOUBLE_EQ(six.rows[0].scale, 1.0);
  EXPECT_EQ(six.rows[0].symmetry, 1);

  const Manifest seven = parseManifest("split,image,label,x,y,angle,scale\n"
                                       "train,a.png,mug,1,2,0,1\n"
                                       "test,b.png,mug,3,4,5,0.7\n"
                                       "test,c.png,mug,3,4,5,\n",
                                       "/d/m.csv");
  EXPECT_EQ(seven.columns, 7);
  ASSERT_EQ(seven.rows.size(), 3u);
  EXPECT_DOUBLE_EQ(seven.rows[1].scale, 0.7);
  EXPECT_DOUBLE_EQ(seven.rows[2].scale, 1.0);  // empty: the default
  EXPECT_EQ(seven.rows[1].symmetry, 1);

  const Manifest eight = parseManifest("split,image,label,x,y,angle,scale,symmetry\n"
                                       "train,a.png,box,1,2,0,1,2\n"
                                       "train,a.png,ball,1,2,0,,0\n"
                                       "train,a.png,mug,1,2,0,1,\n"
                                       "test,b.png,box,3,4,5,1.4,2\n"
                                       "test,b.png,ball,3,4,5,0.85,0\n"
                                       "test,c.png,mug, 3 , 4 , 5 , 1.2 , 1 \n",
                                       "/d/m.csv");
  EXPECT_EQ(eight.columns, 8);
  ASSERT_EQ(eight.rows.size(), 6u);
  EXPECT_EQ(eight.rows[0].symmetry, 2);
  EXPECT_EQ(eight.rows[1].symmetry, 0);
  EXPECT_DOUBLE_EQ(eight.rows[1].scale, 1.0);
  EXPECT_EQ(eight.rows[2].symmetry, 1);
  EXPECT_DOUBLE_EQ(eight.rows[3].scale, 1.4);
  EXPECT_EQ(eight.rows[4].symmetry, 0);
  EXPECT_DOUBLE_EQ(eight.rows[5].scale, 1.2);
  const auto tests = eight.tests();
  ASSERT_EQ(tests.size(), 2u);
  EXPECT_EQ(tests[0].answers.size(), 2u);
  EXPECT_DOUBLE_EQ(tests[0].answers[1].scale, 0.85);
}

TEST(Manifest, BadScaleAndSymmetryValuesAreRefusedWithTheirLine) {
  const std::string h7 = "split,image,label,x,y,angle,scale\n";
  const std::string h8 = "split,image,label,x,y,angle,scale,symmetry\n";
  const std::string train8 = "train,a.png,mug,1,2,0,1,1\n";
  // Headers: the optional columns come in their order, nothing else.
  EXPECT_NE(errorOf("split,image,label,x,y,angle,symmetry\n").find("m.csv:1: the header must be"),
            std::string::npos);
  EXPECT_NE(errorOf("split,image,label,x,y,angle,scale,symmetry,colour\n").find("optionally followed"),
            std::string::npos);
  EXPECT_NE(errorOf("split,image,label,x,y,angle,size\n").find("the header"), std::string::npos);
  // Rows have as many fields as the header.
  EXPECT_NE(errorOf(h8 + "train,a.png,mug,1,2,0,1\n").find("m.csv:2: expected 8 fields, found 7"),
            std::string::npos);
  EXPECT_NE(errorOf(h7 + "train,a.png,mug,1,2,0\n").find("expected 7 fields, found 6"), std::string::npos);
  // Scale: a finite positive number, 1 on train rows.
  EXPECT_NE(errorOf(h7 + "train,a.png,mug,1,2,0,1\ntest,b.png,mug,1,2,0,0\n").find("m.csv:3: scale '0' must be positive"),
            std::string::npos);
  EXPECT_NE(errorOf(h7 + "train,a.png,mug,1,2,0,1\ntest,b.png,mug,1,2,0,-1.2\n").find("must be positive"),
            std::string::npos);
  EXPECT_NE(errorOf(h7 + "train,a.png,mug,1,2,0,1\ntest,b.png,mug,1,2,0,big\n").find("scale 'big' is not a finite number"),
            std::string::npos);
  EXPECT_NE(errorOf(h7 + "train,a.png,mug,1,2,0,inf\n").find("scale 'inf'"), std::string::npos);
  EXPECT_NE(errorOf(h7 + "train,a.png,mug,1,2,0,1.2\n").find("a train row's scale must be 1"),
            std::string::npos);
  // Symmetry: a whole number in 0..360, one value per label.
  EXPECT_NE(errorOf(h8 + "train,a.png,mug,1,2,0,1,2.5\n").find("m.csv:2: symmetry '2.5' is not a whole number in 0..360"),
            std::string::npos);
  EXPECT_NE(errorOf(h8 + "train,a.png,mug,1,2,0,1,-1\n").find("symmetry '-1'"), std::string::npos);
  EXPECT_NE(errorOf(h8 + "train,a.png,mug,1,2,0,1,361\n").find("symmetry '361'"), std::string::npos);
  EXPECT_NE(errorOf(h8 + "train,a.png,mug,1,2,0,1,two\n").find("symmetry 'two'"), std::string::npos);
  EXPECT_NE(errorOf(h8 + "train,a.png,mug,1,2,0,1,99999999999999999999\n").find("not a whole number"),
            std::string::npos);
  EXPECT_NE(errorOf(h8 + train8 + "test,b.png,mug,1,2,0,1,2\n")
                .find("m.csv:3: 'mug' has symmetry 2 here but 1 on line 2"),
            std::string::npos);
  EXPECT_NE(errorOf(h8 + train8 + "test,b.png,mug,1,2,0,1,\ntest,c.png,mug,1,2,0,1,0\n").find("m.csv:4:"),
            std::string::npos);
  EXPECT_EQ(errorOf(h8 + train8 + "test,b.png,mug,1,2,0,0.5,1\n"), "");
}
